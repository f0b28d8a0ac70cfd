"""Python results equal the CLI's on the same data: the same data sets, models (file bytes), CV choices and
predictions. The CLI is the reference: the estimator must translate its keywords exactly as `dynkern fit`
translates its flags."""

import json

import numpy as np
import pytest

import dynkern
from conftest import read_csv, write_dataset


def test_simulate_equals_cli(cli, tmp_path):
    cli("simulate", "--dof", 3, "--robot-seed", 5, "--seed", 1, "--samples", 150, "--friction", "--normalize",
        "--noise", 0.02, "--out", tmp_path / "d.csv", "--clean-out", tmp_path / "c.csv", "--robot-out",
        tmp_path / "r.json")
    sim = dynkern.simulate(dynkern.Robot.random(3, seed=5), 150, seed=1, friction=True, normalize=True, noise=0.02)
    names, d = read_csv(tmp_path / "d.csv")
    assert names[:9] == ["q1", "q2", "q3", "qd1", "qd2", "qd3", "qdd1", "qdd2", "qdd3"]
    np.testing.assert_array_equal(sim.X, d[:, :9])  # 17 digits: bit for bit
    np.testing.assert_array_equal(sim.tau, d[:, 9:])
    np.testing.assert_array_equal(sim.clean_tau, read_csv(tmp_path / "c.csv")[1][:, 9:])
    assert json.loads(sim.robot.to_json()) == json.loads((tmp_path / "r.json").read_text())


def test_trajectory_simulation_equals_cli(cli, tmp_path):
    robot = dynkern.Robot.random(2, seed=3)
    robot.save_json(tmp_path / "robot.json")
    cli("simulate", "--robot", tmp_path / "robot.json", "--seed", 4, "--samples", 80, "--trajectory", "--trajectory-harmonics", 3,
        "--trajectory-band", "0.2,0.8", "--trajectory-rate", 50, "--trajectory-count", 2, "--qd-range", "-1,1.5",
        "--out", tmp_path / "t.csv")
    sim = dynkern.simulate(robot, 80, seed=4, trajectory=True, harmonics=3, band=(0.2, 0.8), rate=50, count=2,
                           qd_range=(-1, 1.5))
    d = read_csv(tmp_path / "t.csv")[1]
    np.testing.assert_array_equal(sim.X, d[:, :6])
    np.testing.assert_array_equal(sim.tau, d[:, 6:])


# (KernelRidge keywords, the same settings as `dynkern fit` flags)
FITS = {
    "pol-raw": (dict(kernel="pol", sigma=2.0, lam=1e-6, cv=0), ["--kernel", "pol", "--sigma", 2, "--lambda", 1e-6]),
    "rbf-per-joint-lambda-scaled": (
        dict(kernel="rbf", sigma=3.0, lam=[1e-3, 1e-2, 1e-1], cv=0, scale_inputs=True, standardize_targets=True),
        ["--kernel", "rbf", "--sigma", 3, "--lambda", "1e-3,1e-2,1e-1", "--scale-inputs", "--standardize-targets"]),
    "rbfs-cv-auto": (dict(kernel="rbfs", cv=3, ignore_q="auto", seed=4),
                     ["--kernel", "rbfs", "--cv", 3, "--ignore-q", "auto", "--seed", 4]),
    "mkl-cv-grids-raw": (
        dict(kernel="mkl", cv=2, sigma_grid=[1, 4], sigma_rbfs_grid=[2, 8], delta_grid=[0.2, 0.8],
             lambda_grid=[1e-4, 1e-2], scale_inputs=False),
        ["--kernel", "mkl", "--cv", 2, "--sigma-grid", "1,4", "--sigma-rbfs-grid", "2,8", "--delta-grid", "0.2,0.8",
         "--lambda-grid", "1e-4,1e-2", "--raw"]),
    "pol-cv-fixed-sigma-ignore": (dict(kernel="pol", cv=3, sigma=1.0, ignore_q=1, lam=[1e-5, 1e-3]),
                                  ["--kernel", "pol", "--cv", 3, "--sigma", 1, "--ignore-q", 1, "--lambda", "1e-5,1e-3"]),
    "rbfs-cv-contiguous": (dict(kernel="rbfs", cv=3, cv_split="contiguous", sigma_grid_median=[2, 8]),
                           ["--kernel", "rbfs", "--cv", 3, "--cv-split", "contiguous", "--sigma-grid-median", "2,8"]),
    "nystrom-pivoted": (dict(kernel="rbfs", solver="nystrom", rank=60, centres="pivoted", sigma=4.0, lam=1e-4, cv=0,
                             seed=2),
                        ["--kernel", "rbfs", "--solver", "nystrom", "--rank", 60, "--centres", "pivoted", "--sigma", 4,
                         "--lambda", 1e-4, "--seed", 2]),
    "nystrom-cv": (dict(kernel="rbf", solver="nystrom", rank=50, cv=3, sigma_grid_median=[1, 4]),
                   ["--kernel", "rbf", "--solver", "nystrom", "--rank", 50, "--cv", 3, "--sigma-grid-median", "1,4"]),
    "rff": (dict(kernel="rbfs", solver="rff", rank=200, sigma=4.0, lam=1e-3, cv=0, seed=9),
            ["--kernel", "rbfs", "--solver", "rff", "--rank", 200, "--sigma", 4, "--lambda", 1e-3, "--seed", 9]),
    "sparse-lowrank": (dict(kernel="rbfs", solver="sparse-lowrank", rank=40, taper_radius=2.0, sigma=4.0, lam=1e-3,
                            cv=0),
                       ["--kernel", "rbfs", "--solver", "sparse-lowrank", "--rank", 40, "--taper-radius", 2,
                        "--sigma", 4, "--lambda", 1e-3]),
    "sparse-lowrank-cv": (dict(kernel="rbfs", solver="sparse-lowrank", rank=40, cv=2, taper_radius_grid=[1.5, 2.5],
                               sigma_grid=[4.0], lambda_grid=[1e-3, 1e-1]),
                          ["--kernel", "rbfs", "--solver", "sparse-lowrank", "--rank", 40, "--cv", 2,
                           "--taper-radius-grid", "1.5,2.5", "--sigma-grid", 4, "--lambda-grid", "1e-3,1e-1"]),
}


@pytest.mark.parametrize("name", sorted(FITS))
def test_fit_equals_cli(name, cli, data3, tmp_path):
    kwargs, flags = FITS[name]
    train, test = data3
    write_dataset(tmp_path / "train.csv", train.X, train.tau)
    write_dataset(tmp_path / "test.csv", test.X, test.tau)
    out = cli("fit", "--data", tmp_path / "train.csv", "--model", tmp_path / "cli.dkm", *flags)

    est = dynkern.KernelRidge(**kwargs).fit(train.X, train.tau)
    for p, part in enumerate(est.fit_info_["parts"], start=1):  # what each part's solver did, as the CLI says
        joints = ",".join(map(str, part["joints"]))
        assert f"part {p} (joints {joints}): {part['kernel']}, {part['description'][0]}" in out
    # The same model, byte for byte (CV record included): everything below follows, checked anyway.
    assert est.model_.to_bytes() == (tmp_path / "cli.dkm").read_bytes()
    cli_model = dynkern.load_model(str(tmp_path / "cli.dkm"))
    assert est.model_.joints == cli_model.joints  # the CV choices per joint
    cli("predict", "--model", tmp_path / "cli.dkm", "--data", tmp_path / "test.csv", "--out", tmp_path / "p.csv")
    predicted = read_csv(tmp_path / "p.csv")[1]
    np.testing.assert_allclose(est.predict(test.X), predicted, rtol=1e-12, atol=0)


def test_time_series_are_split_contiguously_as_by_the_cli(cli, tmp_path):
    robot = dynkern.Robot.random(2, seed=3)
    sim = dynkern.simulate(robot, 200, seed=4, trajectory=True, normalize=True)
    write_dataset(tmp_path / "traj.csv", sim.X, sim.tau)
    out = cli("fit", "--data", tmp_path / "traj.csv", "--model", tmp_path / "cli.dkm", "--kernel", "rbfs", "--cv", 3)
    est = dynkern.KernelRidge(kernel="rbfs", cv=3).fit(sim.X, sim.tau)
    assert est.fit_info_["cv_split"] == "contiguous"
    assert f"folds: contiguous ({est.fit_info_['cv_split_reason']})" in out
    assert est.model_.to_bytes() == (tmp_path / "cli.dkm").read_bytes()
    folds = est.cv_results_["folds"]
    assert list(folds) == sorted(folds)  # blocks of consecutive rows


def test_cv_choices_match_the_cli_record(data3):
    """The estimator's chosen parameters are those the library records in the model (the CLI prints them)."""
    train, _ = data3
    est = dynkern.KernelRidge(kernel="rbfs", cv=3, ignore_q="auto").fit(train.X, train.tau)
    chosen = json.loads(est.model_.info_json)["cv"]["chosen"]
    for j, c in enumerate(chosen):
        assert c["sigma"] == est.sigma_[j] and c["lambda"] == est.lambda_[j]
        assert tuple(c["ignore_q"]) == est.ignore_q_[j]
        best = est.best_index_[j]
        assert c["validation_mse"] == est.cv_results_["mean_test_mse"][best, j]


def test_python_model_predicts_identically_in_the_cli(cli, data3, tmp_path):
    train, test = data3
    est = dynkern.KernelRidge(kernel="mkl", cv=3).fit(train.X, train.tau)
    est.save(str(tmp_path / "py.dkm"))
    write_dataset(tmp_path / "test.csv", test.X, test.tau)
    cli("predict", "--model", tmp_path / "py.dkm", "--data", tmp_path / "test.csv", "--out", tmp_path / "p.csv")
    np.testing.assert_array_equal(est.predict(test.X), read_csv(tmp_path / "p.csv")[1])
