"""The bindings against independent references: the kernels of SPEC section 2 written out in numpy,
scikit-learn's rbf_kernel and KernelRidge, closed forms of the dynamics and of pol's function space."""

import numpy as np
import pytest
from sklearn.kernel_ridge import KernelRidge as SkKernelRidge
from sklearn.metrics import r2_score
from sklearn.metrics.pairwise import rbf_kernel

import dynkern


def split(X):
    n = X.shape[1] // 3
    return X[:, :n], X[:, n:2 * n], X[:, 2 * n:]


def active(n, ignore_q):
    return [i for i in range(n) if i + 1 not in ignore_q]


def k_sigma(qx, qy, sigma, ignore_q):
    a = active(qx.shape[1], ignore_q)
    delta = qx[:, None, a] - qy[None, :, a]
    prod = np.prod((np.cos(delta) + sigma) / (1 + sigma), axis=2)
    return prod - (sigma / (1 + sigma)) ** len(a) + 1


def k_pol(X, Y, sigma, ignore_q=()):
    (qx, vx, ax), (qy, vy, ay) = split(X), split(Y)
    n = qx.shape[1]
    ks = k_sigma(qx, qy, sigma, ignore_q)
    return (ax @ ay.T / n + (vx @ vy.T / n) ** 2) * ks**2 + ks - 1


def gaussian(F, G, sigma):
    d2 = ((F[:, None, :] - G[None, :, :]) ** 2).sum(axis=2)
    return np.exp(-d2 / (2 * sigma))


def phi_rbfs(X, ignore_q=()):
    q, v, a = split(X)
    keep = active(q.shape[1], ignore_q)
    return np.hstack([np.cos(q[:, keep]), np.sin(q[:, keep]), v, a])


def phi_rbf(X, ignore_q=()):
    q, v, a = split(X)
    return np.hstack([q[:, active(q.shape[1], ignore_q)], v, a])


def reference(kernel, X, Y, sigma, sigma_rbfs=1.0, delta=0.5, ignore_q=()):
    if kernel == "pol":
        return k_pol(X, Y, sigma, ignore_q)
    if kernel == "rbf":
        return gaussian(phi_rbf(X, ignore_q), phi_rbf(Y, ignore_q), sigma)
    if kernel == "rbfs":
        return gaussian(phi_rbfs(X, ignore_q), phi_rbfs(Y, ignore_q), sigma)
    scale = X.shape[0] / np.trace(k_pol(X, X, sigma, ignore_q))  # mkl: n / tr K_pol on X
    return delta * scale * k_pol(X, Y, sigma, ignore_q) + (1 - delta) * gaussian(
        phi_rbfs(X, ignore_q), phi_rbfs(Y, ignore_q), sigma_rbfs)


@pytest.fixture(scope="module")
def states():
    rng = np.random.default_rng(3)
    # 131 and 37 rows: not multiples of the tile size (128, and 16 below)
    return rng.uniform(-2, 2, size=(131, 9)), rng.uniform(-2, 2, size=(37, 9))


@pytest.mark.parametrize("kernel", ["pol", "rbf", "rbfs", "mkl"])
@pytest.mark.parametrize("ignore_q", [(), (1,), (1, 3)])
def test_gram_equals_the_spec_formulas(kernel, ignore_q, states):
    X, Y = states
    p = dict(sigma=1.7, sigma_rbfs=2.5, delta=0.3, ignore_q=list(ignore_q))
    K = dynkern.gram(kernel, X, **p, tile_size=16)
    np.testing.assert_allclose(K, reference(kernel, X, X, **p), rtol=1e-12, atol=1e-14)
    assert np.array_equal(K, K.T)  # exactly symmetric
    if kernel == "mkl":  # the cross matrix takes the trace scale from X; give X's explicitly
        scale = X.shape[0] / np.trace(k_pol(X, X, 1.7, ignore_q))
        K_xy = dynkern.gram(kernel, X, Y, **p, trace_scale=scale)
        expected = 0.3 * scale * k_pol(X, Y, 1.7, ignore_q) + 0.7 * gaussian(phi_rbfs(X, ignore_q),
                                                                           phi_rbfs(Y, ignore_q), 2.5)
    else:
        K_xy = dynkern.gram(kernel, X, Y, **p)
        expected = reference(kernel, X, Y, **p)
    np.testing.assert_allclose(K_xy, expected, rtol=1e-12, atol=1e-14)


def test_rbf_gram_equals_scikit_learn(states):
    X, Y = states
    np.testing.assert_allclose(dynkern.gram("rbf", X, Y, sigma=0.8), rbf_kernel(X, Y, gamma=1 / 1.6), rtol=1e-12)


def test_exact_rbf_fit_equals_scikit_learn_kernel_ridge(data3):
    train, test = data3
    ours = dynkern.KernelRidge(kernel="rbf", sigma=2.0, lam=1e-2, cv=0).fit(train.X, train.tau)
    theirs = SkKernelRidge(kernel="rbf", gamma=1 / 4.0, alpha=1e-2).fit(train.X, train.tau)
    np.testing.assert_allclose(ours.predict(test.X), theirs.predict(test.X), rtol=1e-9, atol=1e-11)
    assert ours.score(test.X, test.tau) == pytest.approx(r2_score(test.tau, ours.predict(test.X)), rel=1e-15)


def test_pol_reproduces_rigid_body_torques():
    """SPEC 2: pol's space holds the torques of any serial revolute robot; N = 2 has dimension 188 < 400."""
    robot = dynkern.Robot.random(2, seed=11)
    train = dynkern.simulate(robot, 400, seed=1)
    test = dynkern.simulate(robot, 100, seed=2)
    est = dynkern.KernelRidge(kernel="pol", sigma=1.0, lam=1e-10, cv=0).fit(train.X, train.tau)
    error = est.predict(test.X) - test.tau
    assert np.sqrt(np.mean(error**2)) < 1e-6 * np.sqrt(np.mean(test.tau**2))


def test_rnea_closed_forms(robot3):
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-2, 2, size=(3, 3))
    g = robot3.gravity_torques(q)
    np.testing.assert_array_equal(robot3.rnea(q, np.zeros(3), np.zeros(3)), g)
    M = robot3.mass_matrix(q)
    np.testing.assert_allclose(robot3.rnea(q, np.zeros(3), qdd), M @ qdd + g, rtol=1e-12, atol=1e-12)
    assert np.all(np.linalg.eigvalsh((M + M.T) / 2) > 0)
    b = np.array([l["viscous"] for l in robot3.links])
    c = np.array([l["coulomb"] for l in robot3.links])
    np.testing.assert_allclose(robot3.friction_torques(qd), b * qd + c * np.sign(qd), rtol=1e-15)


def test_simulated_torques_are_the_rnea_of_the_states(robot3):
    sim = dynkern.simulate(robot3, 50, seed=3)  # no friction, normalisation or noise: tau = RNEA(x)
    q, qd, qdd = split(sim.X)
    np.testing.assert_array_equal(robot3.rnea(q, qd, qdd), sim.tau)
    np.testing.assert_array_equal(robot3.rnea(q[7], qd[7], qdd[7]), sim.tau[7])
    assert sim.torque_scale is None and np.array_equal(sim.tau, sim.clean_tau)
    norm = dynkern.simulate(robot3, 50, seed=3, normalize=True)
    np.testing.assert_allclose(norm.tau * norm.torque_scale, sim.tau, rtol=1e-15)
    np.testing.assert_array_equal(np.abs(norm.tau).max(axis=0), 1.0)
    np.testing.assert_array_equal(norm.robot.torque_scale, norm.torque_scale)


def test_predictor_agrees_with_batch_prediction(data3):
    train, test = data3
    est = dynkern.KernelRidge(kernel="mkl", cv=3).fit(train.X, train.tau)
    p = dynkern.Predictor(est.model_)
    batch = est.predict(test.X)
    single = np.array([p.predict(x) for x in test.X])
    np.testing.assert_allclose(single, batch, rtol=1e-12, atol=1e-12 * np.abs(batch).max())
    out = np.empty(3)
    assert p.predict(test.X[0], out=out) is out and np.array_equal(out, single[0])
    assert (p.dof, p.input_size) == (3, 9)
