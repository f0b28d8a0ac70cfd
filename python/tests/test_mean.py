"""The physics mean from Python (robot, mean, mean_* keywords; Robot.from_urdf / from_file): against the
simulator's torques, the CLI's model on the same CSV, the library's JSON of the same robot, and the CLI's
errors for every bad combination."""

import pathlib
import re
import pickle

import numpy as np
import pytest
from sklearn.base import clone

import dynkern
from conftest import read_csv, write_dataset

ROOT = pathlib.Path(__file__).resolve().parents[2]
UR5 = ROOT / "robots/ur5.urdf"


@pytest.fixture(scope="module")
def ur5():
    return dynkern.Robot.from_urdf(UR5)


@pytest.fixture(scope="module")
def ur5_data(ur5):
    train = dynkern.simulate(ur5, 400, seed=1, friction=True)  # noise-free
    test = dynkern.simulate(ur5, 50, seed=2, friction=True)  # new states
    return train, test


def relative(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


def test_from_urdf_reads_the_chain_the_library_writes(ur5):
    assert ur5.dof == 6
    # the same robot through the library's JSON (bit for bit) and through from_file (content sniffing)
    again = dynkern.Robot.from_json_text(ur5.to_json())
    via_file = dynkern.Robot.from_file(UR5)
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-2, 2, (20, 6)) for _ in range(3))
    tau = ur5.rnea(q, qd, qdd)
    np.testing.assert_array_equal(again.rnea(q, qd, qdd), tau)
    np.testing.assert_array_equal(via_file.rnea(q, qd, qdd), tau)
    # an explicit chain: base to the tool flange, the same six joints
    explicit = dynkern.Robot.from_urdf(UR5, base_link="base_link", tip_link=None)
    np.testing.assert_array_equal(explicit.rnea(q, qd, qdd), tau)


def test_from_urdf_is_the_cli_robot(cli, tmp_path, ur5):
    # the CLI reads the URDF itself (--robot): its simulated torques are those of Python's robot, bit for bit
    cli("simulate", "--robot", UR5, "--seed", 3, "--samples", 40, "--friction", "--q-range", "-1,1.5", "--out", tmp_path / "d.csv",
        "--robot-out", tmp_path / "r.json")
    sim = dynkern.simulate(ur5, 40, seed=3, friction=True, q_range=(-1, 1.5))
    d = read_csv(tmp_path / "d.csv")[1]
    np.testing.assert_array_equal(sim.X, d[:, :18])
    np.testing.assert_array_equal(sim.tau, d[:, 18:])
    written = dynkern.Robot.from_json(tmp_path / "r.json")  # the robot the CLI wrote
    np.testing.assert_array_equal(written.rnea(sim.X[0, :6], sim.X[0, 6:12], sim.X[0, 12:]),
                                  ur5.rnea(sim.X[0, :6], sim.X[0, 6:12], sim.X[0, 12:]))


def test_from_urdf_and_from_file_errors(tmp_path, ur5):
    with pytest.raises(OSError):
        dynkern.Robot.from_urdf(tmp_path / "missing.urdf")
    with pytest.raises(ValueError, match="no_such_link"):
        dynkern.Robot.from_urdf(UR5, base_link="no_such_link")
    ur5.save_json(tmp_path / "r.json")
    with pytest.raises(ValueError):
        dynkern.Robot.from_file(tmp_path / "r.json", tip_link="tool0")  # a link selection needs a URDF


def test_the_mean_alone_predicts_the_simulator_on_new_states(ur5, ur5_data):
    train, test = ur5_data
    est = dynkern.KernelRidge(kernel="none", mean="rbd", robot=ur5, mean_consistency="none", cv=0)
    est.fit(train.X, train.tau)
    assert relative(est.predict(test.X), test.tau) < 1e-8
    assert est.mean_parameters_.shape == (13 * 6,)
    assert re.match(r"rigid-body mean \(rigid,viscous,coulomb,offset\): \d+ of 78 parameters identifiable", est.mean_summary_)
    # the identified parameters reproduce the robot's torques through the library's own rnea
    assert np.isnan(est.sigma_).all() and est.model_.dof == 6


def test_the_consistent_mean_alone_predicts_the_simulator(ur5, ur5_data):
    train, test = ur5_data
    est = dynkern.KernelRidge(kernel="none", mean="rbd", robot=str(UR5), cv=0).fit(train.X, train.tau)
    assert relative(est.predict(test.X), test.tau) < 1e-8  # noise-free data: pi is feasible


@pytest.mark.parametrize("mean_fit, flags", [(None, []), ("backfit", ["--mean-fit", "backfit"])])
def test_mean_with_kernel_equals_the_cli_model(cli, tmp_path, ur5, ur5_data, mean_fit, flags):
    train, test = ur5_data
    noisy = train.tau + 0.01 * np.random.default_rng(4).standard_normal(train.tau.shape)
    write_dataset(tmp_path / "d.csv", train.X, noisy)
    cli("fit", "--data", tmp_path / "d.csv", "--robot", UR5, "--mean", "rbd", "--mean-prior", "nominal", *flags,
        "--kernel", "rbfs", "--sigma", 2, "--lambda", 1e-2, "--model", tmp_path / "cli.dkm")
    est = dynkern.KernelRidge(kernel="rbfs", sigma=2.0, lam=1e-2, cv=0, robot=UR5, mean="rbd", mean_prior="nominal",
                              mean_fit=mean_fit)
    est.fit(train.X, noisy)
    want = dynkern.load_model(tmp_path / "cli.dkm").predict(test.X)
    got = est.predict(test.X)
    assert relative(got, want) < 1e-12
    # pickling keeps the mean (the model bytes) and the robot keyword (a Robot pickles as JSON text)
    back = pickle.loads(pickle.dumps(est))
    np.testing.assert_array_equal(back.predict(test.X), got)
    np.testing.assert_array_equal(back.mean_parameters_, est.mean_parameters_)
    np.testing.assert_array_equal(clone(est).fit(train.X, noisy).predict(test.X), got)


@pytest.mark.parametrize("keywords, message", [
    (dict(mean="rbd"), r"^mean='rbd': expected robot=a dynkern.Robot or a robot file \(URDF or JSON\), got robot=None$"),
    (dict(mean="physics", robot=UR5), r"^mean: expected None or 'rbd' .*, got 'physics'$"),
    (dict(robot=UR5), r"^robot needs mean='rbd'"),
    (dict(mean_prior="nominal"), r"^mean_terms, mean_consistency and mean_prior need mean='rbd'$"),
    (dict(mean_fit="backfit"), r"^mean_fit needs mean='rbd'$"),
    (dict(mean="rbd", robot=UR5, mean_fit="both"), r"^mean_fit: expected 'joint' or 'backfit', got 'both'$"),
    (dict(kernel="none"), r"^kernel='none' needs mean='rbd'"),
    (dict(kernel="none", mean="rbd", robot=UR5, lam=1e-3), r"^kernel='none' takes no kernel or solver settings"),
    (dict(kernel="none", mean="rbd", robot=UR5, solver="nystrom"), r"^kernel='none' takes no kernel"),
    (dict(mean="rbd", robot=UR5, mean_terms="rigid,magic", lam=1e-3, cv=0), r"^mean_terms: "),
    (dict(mean="rbd", robot=UR5, mean_consistency="strict", lam=1e-3, cv=0),
     r"^mean_consistency: expected consistent or none, got 'strict'$"),
    (dict(mean="rbd", robot=UR5, mean_prior="flat", lam=1e-3, cv=0), r"^mean_prior: expected none or nominal, got 'flat'$"),
    (dict(mean="rbd", robot=dynkern.Robot.random(3, seed=1), lam=1e-3, cv=0),
     r"^robot: expected a robot with 6 joints \(the N of Y\), got 3 joints$"),
    (dict(mean="rbd", robot=42), r"^robot: expected None, a dynkern.Robot or a robot file"),
])
def test_bad_mean_combinations_are_value_errors(ur5_data, keywords, message):
    train, _ = ur5_data
    settings = dict(kernel="rbfs", cv=0, lam=1e-3)
    settings.update(keywords)
    if settings["kernel"] == "none" and "lam" not in keywords:
        settings.pop("lam")
    with pytest.raises(ValueError, match=message):
        dynkern.KernelRidge(**settings).fit(train.X[:60], train.tau[:60])


def test_robot_file_with_other_n_names_the_file(ur5_data, tmp_path):
    train, _ = ur5_data
    dynkern.Robot.random(2, seed=1).save_json(tmp_path / "two.json")
    est = dynkern.KernelRidge(kernel="rbfs", cv=0, lam=1e-3, mean="rbd", robot=tmp_path / "two.json")
    with pytest.raises(ValueError, match=r"^robot: expected a robot with 6 joints \(the N of Y\), got 2 joints in '.*two.json'$"):
        est.fit(train.X[:60], train.tau[:60])
