"""General data (SPEC 9): KernelRidge(kernel="rbf") on any X (n x d) and Y (n x k or 1-D y) is kernel ridge
regression, checked against scikit-learn's KernelRidge on its diabetes data set (442 x 10): fits, every solver,
cross-validation against a loop of scikit-learn fits, GridSearchCV / cross_val_score / Pipeline, pickling, the
Gram matrix, Predictor, and the CLI on x1..xd,y1..yk files (the same model bytes)."""

import pickle

import numpy as np
import pytest
from sklearn.datasets import load_diabetes
from sklearn.kernel_ridge import KernelRidge as SkKR
from sklearn.metrics.pairwise import rbf_kernel
from sklearn.model_selection import GridSearchCV, KFold, cross_val_score
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

import dynkern
from conftest import read_csv

KR = dynkern.KernelRidge
SIGMA, LAM = 0.05, 1e-2  # rbf exp(-|x - y|^2 / (2 sigma)) is scikit-learn's gamma = 1 / (2 sigma)


@pytest.fixture(scope="module")
def diabetes():
    X, y = load_diabetes(return_X_y=True)
    return X, y, np.c_[y, 10 * np.sqrt(y)]  # one target; two outputs


def sklearn_fit(X, Y, sigma=SIGMA, lam=LAM):
    return SkKR(kernel="rbf", gamma=1.0 / (2.0 * sigma), alpha=lam).fit(X, Y)


def test_fit_and_predict_equal_scikit_learn(diabetes):
    X, y, Y = diabetes
    test = X[::7] + 0.01
    est = KR(kernel="rbf", sigma=SIGMA, lam=LAM, cv=0).fit(X, Y)
    assert est.n_features_in_ == 10 and est.n_outputs_ == 2
    assert est.model_.inputs == 10 and est.model_.dof == 2 and est.model_.n_features_in == 10
    want = sklearn_fit(X, Y).predict(test)
    np.testing.assert_allclose(est.predict(test), want, rtol=0, atol=1e-10 * np.abs(want).max())
    one = KR(kernel="rbf", sigma=SIGMA, lam=LAM, cv=0).fit(X, y)  # 1-D y: 1-D predictions
    assert one.predict(test).shape == (len(test),)
    np.testing.assert_allclose(one.predict(test), want[:, 0], rtol=0, atol=1e-10 * np.abs(want).max())
    assert one.score(X, y) == pytest.approx(sklearn_fit(X, y).score(X, y), rel=1e-10)


@pytest.mark.parametrize("kwargs, tolerance", [
    (dict(solver="nystrom", rank=442), 1e-6),  # m = n centres: exact KRR by another algorithm
    (dict(solver="rff", rank=2000, seed=1), 0.05),
    (dict(solver="sparse-lowrank", rank=60, taper_radius=1.0, seed=1), 0.05),
])
def test_every_solver_approximates_scikit_learn(diabetes, kwargs, tolerance):
    X, _, Y = diabetes
    est = KR(kernel="rbf", sigma=SIGMA, lam=LAM, cv=0, **kwargs).fit(X, Y)
    want = sklearn_fit(X, Y).predict(X)
    assert np.linalg.norm(est.predict(X) - want) <= tolerance * np.linalg.norm(want)


def test_cross_validation_equals_a_loop_of_scikit_learn_fits(diabetes):
    X, y, _ = diabetes
    sigmas, lams = [0.02, 0.1], [1e-3, 1e-1]
    est = KR(kernel="rbf", cv=3, sigma_grid=sigmas, lambda_grid=lams, scale_inputs=False).fit(X, y)
    r = est.cv_results_
    folds = r["folds"]
    assert set(folds) == {0, 1, 2}
    for c, params in enumerate(r["params"]):
        errors = np.empty(len(y))
        for f in range(3):
            train, held = folds != f, folds == f
            model = sklearn_fit(X[train], y[train], params["sigma"], params["lambda"])
            errors[held] = (model.predict(X[held]) - y[held]) ** 2
        assert r["mean_test_mse"][c, 0] == pytest.approx(errors.mean(), rel=1e-8), params  # over all held-out rows
    best = int(np.argmin(r["mean_test_mse"][:, 0]))
    assert est.best_index_[0] == best
    assert (est.sigma_[0], est.lambda_[0]) == (r["params"][best]["sigma"], r["params"][best]["lambda"])


def test_scikit_learn_tools_give_scikit_learns_results(diabetes):
    X, _, Y = diabetes
    ours = GridSearchCV(KR(kernel="rbf", lam=LAM, cv=0), {"sigma": [0.02, 0.1]}, cv=KFold(3)).fit(X, Y)
    theirs = GridSearchCV(SkKR(kernel="rbf", alpha=LAM), {"gamma": [1 / 0.04, 1 / 0.2]}, cv=KFold(3)).fit(X, Y)
    np.testing.assert_allclose(ours.cv_results_["mean_test_score"], theirs.cv_results_["mean_test_score"], rtol=1e-9)
    np.testing.assert_allclose(cross_val_score(KR(kernel="rbf", sigma=SIGMA, lam=LAM, cv=0), X, Y[:, 0], cv=KFold(4)),
                               cross_val_score(sklearn_fit(X, Y), X, Y[:, 0], cv=KFold(4)), rtol=1e-9)
    pipe = make_pipeline(StandardScaler(), KR(kernel="rbf", sigma=4.0, lam=LAM, cv=0)).fit(X, Y)
    ref = make_pipeline(StandardScaler(), SkKR(kernel="rbf", gamma=1 / 8.0, alpha=LAM)).fit(X, Y)
    want = ref.predict(X[:40])
    np.testing.assert_allclose(pipe.predict(X[:40]), want, rtol=0, atol=1e-10 * np.abs(want).max())


def test_pickle_gram_and_predictor_on_general_data(diabetes):
    X, _, Y = diabetes
    est = KR(kernel="rbf", cv=2).fit(X, Y)
    again = pickle.loads(pickle.dumps(est))
    assert again.model_.to_bytes() == est.model_.to_bytes()
    np.testing.assert_array_equal(again.predict(X[:30]), est.predict(X[:30]))
    p = dynkern.Predictor(est.model_)
    assert p.input_size == 10
    np.testing.assert_allclose(p.predict(X[5]), est.predict(X[5:6])[0], rtol=1e-12)
    np.testing.assert_allclose(dynkern.gram("rbf", X[:50], X[50:80], sigma=SIGMA),
                               rbf_kernel(X[:50], X[50:80], gamma=1 / (2 * SIGMA)), rtol=1e-13)
    with pytest.raises(ValueError, match="^X: expected 3N columns .*kernel='rbf' takes any number.*, got 10 columns$"):
        dynkern.gram("rbfs", X)


def write_general(path, X, Y=None):
    header = [f"x{i}" for i in range(1, X.shape[1] + 1)]
    values = X
    if Y is not None:
        header += [f"y{i}" for i in range(1, Y.shape[1] + 1)]
        values = np.hstack([X, Y])
    np.savetxt(path, values, delimiter=",", header=",".join(header), comments="", fmt="%.17g")


@pytest.mark.parametrize("kwargs, flags", [
    (dict(sigma=SIGMA, lam=LAM, cv=0), ["--sigma", SIGMA, "--lambda", LAM]),
    (dict(cv=3, lambda_grid=[1e-3, 1e-1]), ["--cv", 3, "--lambda-grid", "1e-3,1e-1"]),
    (dict(solver="nystrom", rank=100, cv=0, sigma=SIGMA, lam=LAM), ["--solver", "nystrom", "--rank", 100, "--sigma",
                                                                     SIGMA, "--lambda", LAM]),
])
def test_general_fit_equals_the_cli(cli, diabetes, tmp_path, kwargs, flags):
    X, _, Y = diabetes
    write_general(tmp_path / "train.csv", X, Y)
    write_general(tmp_path / "inputs.csv", X[:50])
    cli("fit", "--data", tmp_path / "train.csv", "--kernel", "rbf", "--model", tmp_path / "cli.dkm", *flags)
    est = KR(kernel="rbf", **kwargs).fit(X, Y)
    assert est.model_.to_bytes() == (tmp_path / "cli.dkm").read_bytes()
    est.save(tmp_path / "py.dkm")
    cli("predict", "--model", tmp_path / "py.dkm", "--data", tmp_path / "inputs.csv", "--out", tmp_path / "p.csv")
    names, predicted = read_csv(tmp_path / "p.csv")
    assert names == ["y1", "y2"]
    np.testing.assert_array_equal(est.predict(X[:50]), predicted)
