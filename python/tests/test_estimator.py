"""dynkern.KernelRidge as a scikit-learn estimator: the estimator checks, GridSearchCV, cross_val_score,
Pipeline, clone/get_params/set_params, pickling through the model file's bytes, fitted attributes."""

import pickle

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.model_selection import GridSearchCV, KFold, cross_val_score
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer
from sklearn.utils.estimator_checks import check_estimator

import dynkern

KR = dynkern.KernelRidge


def test_scikit_learn_estimator_checks():
    # every check (general data of 1..10 columns and 1..5 outputs); the pandas one is skipped when
    # pandas is not installed (check_estimator turns its SkipTest into a warning)
    check_estimator(KR(kernel="rbf"))


def test_get_params_round_trip_and_clone():
    est = KR(kernel="mkl", cv=2, sigma_grid=(1, 4), lam=(1e-3,), ignore_q="auto", seed=3)
    params = est.get_params()
    assert params["kernel"] == "mkl" and params["sigma_grid"] == (1, 4) and params["ignore_q"] == "auto"
    assert KR(**params).get_params() == params
    assert clone(est).get_params() == params
    est.set_params(kernel="pol", cv=0)
    assert (est.kernel, est.cv) == ("pol", 0)


def test_fitted_attributes_follow_the_cv_record(data3):
    train, _ = data3
    est = KR(kernel="rbfs", cv=3, ignore_q="auto").fit(train.X, train.tau)
    assert est.n_features_in_ == 9 and est.n_outputs_ == 3
    r = est.cv_results_
    mse = r["mean_test_mse"]
    assert mse.shape == (len(r["params"]), 3)
    # each joint's choice is the candidate of least validation MSE (the first of equals), and it is what was fitted
    np.testing.assert_array_equal(est.best_index_, np.argmin(mse, axis=0))
    np.testing.assert_array_equal(r["rank_test_mse"][est.best_index_, range(3)], 1)
    for j in range(3):
        best = r["params"][est.best_index_[j]]
        assert (best["sigma"], best["lambda"], best["ignore_q"]) == (est.sigma_[j], est.lambda_[j], est.ignore_q_[j])
    assert {p["ignore_q"] for p in r["params"]} == {(), (1,)}
    assert len(r["folds"]) == 240 and set(r["folds"]) == {0, 1, 2}
    assert est.fit_info_["scale_inputs"] and not est.fit_info_["standardize_targets"]  # the CLI's cv defaults


def test_without_cv_the_given_parameters_are_fitted(data3):
    train, _ = data3
    est = KR(kernel="mkl", sigma=2.0, sigma_rbfs=3.0, delta=0.25, lam=[1e-3, 1e-2, 1e-1], cv=0).fit(train.X, train.tau)
    assert est.cv_results_ is None and est.best_index_ is None
    np.testing.assert_array_equal(est.lambda_, [1e-3, 1e-2, 1e-1])
    assert set(est.sigma_) == {2.0} and set(est.sigma_rbfs_) == {3.0} and set(est.delta_) == {0.25}
    assert not est.fit_info_["scale_inputs"]


def test_pickle_is_the_model_file(data3, tmp_path):
    train, test = data3
    est = KR(kernel="rbfs", cv=3).fit(train.X, train.tau)
    est.save(tmp_path / "m.dkm")
    file_bytes = (tmp_path / "m.dkm").read_bytes()
    assert est.model_.to_bytes() == file_bytes
    assert est.model_.__getstate__() == file_bytes
    blob = pickle.dumps(est)
    assert file_bytes in blob
    again = pickle.loads(blob)
    np.testing.assert_array_equal(again.predict(test.X), est.predict(test.X))
    assert again.get_params() == est.get_params()
    np.testing.assert_array_equal(again.cv_results_["mean_test_mse"], est.cv_results_["mean_test_mse"])
    robot = pickle.loads(pickle.dumps(train.robot))
    assert robot.to_json() == train.robot.to_json()


def test_one_joint_with_1d_targets():
    sim = dynkern.simulate(dynkern.Robot.random(1, seed=2), 120, seed=1)
    est = KR(kernel="pol", sigma=1.0, lam=1e-8, cv=0).fit(sim.X, sim.tau[:, 0])
    predicted = est.predict(sim.X)
    assert predicted.shape == (120,)
    np.testing.assert_allclose(predicted, sim.tau[:, 0], atol=1e-5 * np.abs(sim.tau).max())
    assert est.score(sim.X, sim.tau[:, 0]) > 0.999999


def test_grid_search_cross_val_score_and_pipeline(data3):
    train, test = data3
    search = GridSearchCV(KR(kernel="rbfs", cv=0, lam=1e-3), {"sigma": [1.0, 4.0, 16.0]}, cv=KFold(3),
                          scoring="neg_mean_squared_error").fit(train.X, train.tau)
    # the reference: the same 3 x 3 fits by hand
    folds = list(KFold(3).split(train.X))
    means = []
    for sigma in (1.0, 4.0, 16.0):
        errors = [np.mean((KR(kernel="rbfs", cv=0, lam=1e-3, sigma=sigma).fit(train.X[a], train.tau[a])
                           .predict(train.X[b]) - train.tau[b]) ** 2) for a, b in folds]
        means.append(-np.mean(errors))
    np.testing.assert_allclose(search.cv_results_["mean_test_score"], means, rtol=1e-12)
    assert search.best_params_["sigma"] == (1.0, 4.0, 16.0)[int(np.argmax(means))]

    scores = cross_val_score(KR(kernel="pol", cv=2), train.X, train.tau, cv=KFold(3))
    by_hand = [KR(kernel="pol", cv=2).fit(train.X[a], train.tau[a]).score(train.X[b], train.tau[b]) for a, b in folds]
    np.testing.assert_array_equal(scores, by_hand)

    scale = np.r_[np.ones(3), np.full(6, 0.5)]
    pipe = make_pipeline(FunctionTransformer(lambda X: X * scale), KR(kernel="rbfs", sigma=4.0, lam=1e-3, cv=0))
    pipe.fit(train.X, train.tau)
    direct = KR(kernel="rbfs", sigma=4.0, lam=1e-3, cv=0).fit(train.X * scale, train.tau)
    np.testing.assert_array_equal(pipe.predict(test.X), direct.predict(test.X * scale))


def test_a_failed_fit_leaves_the_estimator_as_it_was(data3):
    train, test = data3
    est = KR(kernel="rbfs", sigma=4.0, lam=1e-3, cv=0).fit(train.X, train.tau)
    before = est.predict(test.X)
    with pytest.raises(ValueError):
        est.fit(train.X[:, :6], train.tau)  # 6 columns, 3 targets
    assert est.n_features_in_ == 9
    np.testing.assert_array_equal(est.predict(test.X), before)


def test_results_do_not_depend_on_the_thread_count(data3):
    train, test = data3
    one = KR(kernel="mkl", cv=3, n_threads=1).fit(train.X, train.tau)
    two = KR(kernel="mkl", cv=3, n_threads=2).fit(train.X, train.tau)
    assert one.model_.to_bytes() == two.model_.to_bytes()
    np.testing.assert_array_equal(one.predict(test.X), two.predict(test.X))
    before = dynkern.num_threads()
    KR(kernel="rbf", sigma=1.0, lam=1e-3, cv=0, n_threads=1).fit(train.X, train.tau)
    assert dynkern.num_threads() == before  # n_threads applies to the call only
