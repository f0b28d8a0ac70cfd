#!/usr/bin/env python3
"""dynkern from Python, end to end (docs/python.md walks through it).

Simulates a random 3-joint robot with friction and noise, fits each of the
four kernels with cross-validation (every joint choosing its own parameters),
predicts a test set, plots the kernels' errors side by side, runs the same
estimator inside scikit-learn's GridSearchCV, and checks the saved model and
the one-sample Predictor against the batch prediction.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/robot_kernels.py --plot kernels.png

--quick uses small data sets (the test suite runs it so: python/tests/test_example.py).
"""

import argparse
import os
import tempfile
import time

import numpy as np

import dynkern  # first: sets OMP_WAIT_POLICY=PASSIVE before scikit-learn loads OpenMP
from sklearn.model_selection import GridSearchCV


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="small data sets (seconds)")
    parser.add_argument("--plot", default="kernels.png", help="where to write the comparison plot")
    args = parser.parse_args()
    n_train, n_test = (300, 200) if args.quick else (2000, 1000)

    # 1. Data: a random robot, training and test states; the test set is normalised like the training set.
    robot = dynkern.Robot.random(3, seed=7)
    train = dynkern.simulate(robot, n_train, seed=1, friction=True, normalize=True, noise=0.05)
    test = dynkern.simulate(train.robot, n_test, seed=2, friction=True, normalize=True)
    print(f"training: {train.X.shape[0]} samples of N = {robot.dof}; test: {test.X.shape[0]}")

    # 2. Each kernel cross-validated (3 folds; sigma, lambda and for mkl delta per joint), then tested.
    rms = {}
    for kernel in ("pol", "rbf", "rbfs", "mkl"):
        t0 = time.perf_counter()
        est = dynkern.KernelRidge(kernel=kernel, cv=3).fit(train.X, train.tau)
        seconds = time.perf_counter() - t0
        error = est.predict(test.X) - test.clean_tau  # against the noise-free torques
        rms[kernel] = np.sqrt(np.mean(error**2, axis=0))
        chosen = ", ".join(f"tau{j + 1}: sigma {s:.3g} lambda {l:.0e}" for j, (s, l) in
                           enumerate(zip(est.sigma_, est.lambda_)))
        print(f"{kernel:5s} fit {seconds:5.2f} s  test RMS {np.sqrt(np.mean(error**2)):.4f}  R2 "
              f"{est.score(test.X, test.clean_tau):.4f}  ({chosen})")
        if kernel == "mkl":
            best = est

    # 3. The plot: test RMS per joint, one bar per kernel.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    width = 0.2
    joints = np.arange(robot.dof)
    for k, (kernel, values) in enumerate(rms.items()):
        ax.bar(joints + (k - 1.5) * width, values, width, label=kernel)
    ax.set_xticks(joints, [f"tau{j + 1}" for j in joints])
    ax.set_ylabel("test RMS (normalised torque)")
    ax.set_title(f"3-joint robot, friction + noise, {n_train} training samples")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.plot, dpi=100)
    print(f"plot written to {args.plot}")

    # 4. scikit-learn's own search over the same estimator (fixed parameters, no inner CV).
    search = GridSearchCV(dynkern.KernelRidge(kernel="rbfs", cv=0),
                          {"sigma": [2.0, 8.0, 32.0], "lam": [1e-4, 1e-2]}, cv=3,
                          scoring="neg_mean_squared_error").fit(train.X, train.tau)
    print(f"GridSearchCV: best {search.best_params_}, test MSE {-search.score(test.X, test.clean_tau):.4g}")

    # 5. The model file (the CLI's format) and the real-time Predictor.
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "mkl.dkm")
        best.save(path)
        model = dynkern.load_model(path)
    predictor = dynkern.Predictor(model)
    online = np.array([predictor.predict(x) for x in test.X])
    gap = np.abs(online - best.predict(test.X)).max()
    print(f"saved and loaded: {model}; one-sample vs batch prediction: largest difference {gap:.2e}")
    if not gap <= 1e-9 * (1 + np.abs(online).max()):
        raise SystemExit("one-sample and batch predictions differ")


if __name__ == "__main__":
    main()
