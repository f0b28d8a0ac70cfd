#!/usr/bin/python3
"""The physics mean's predictive variance, measured (docs/uncertainty.md, "The physics mean"):
rewrites the part of docs/uncertainty.md between <!-- BEGIN MEAN --> and <!-- END MEAN -->.

    /usr/bin/python3 scripts/mean_variance_study.py [--out out/mean-variance] [--threads T] [--no-docs]

A random 7-DOF arm with friction (simulate --dof 7 --robot-seed 5), torques in N·m with
Gaussian noise of known σ = 0.05 N·m: the mean's model class (rigid body + viscous + Coulomb
+ offset) is exact. Trained on 1000 samples of 5 slow trajectories, REPEATS = 10 times with
different seeds (independent training sets: one set's test errors all share one parameter
error, so the latent calibration needs several); tested on 1000 samples of (slow) 5 other
slow trajectories, (fast) the same kind at 3x speed (q̇ x3, q̈ x9), (uniform) uniform states. Models, all fitted with --store-variance: the mean alone (physically
consistent, and --mean-consistency none), and the mean with rbfs under 3-fold CV on its
residual. Metrics on the test rows and all joints, with the predictive std: coverage of the
95 % interval, mean and variance of z = (tau - mean)/std, NLPD; the latent calibration
z_latent = (tau_clean - mean)/std_latent against the noise-free torques; the noise std the model reports (sqrt of std^2 - latent std^2, true
0.05); the median latent std. DYNKERN names the tool (default build/cli/dynkern).
"""
import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from uncertainty_study import Z95, columns, publish, read_csv, run  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BEGIN = "<!-- BEGIN MEAN -->"
END = "<!-- END MEAN -->"
SIGMA = 0.05
ROBOT = ["--dof", "7", "--robot-seed", "5"]
SLOW = ["--friction", "--trajectory", "--trajectory-count", "5", "--trajectory-rate", "20"]
FAST = ["--friction", "--trajectory", "--trajectory-count", "5", "--trajectory-rate", "60", "--trajectory-band", "0.3,3",
        "--qd-range", "-6,6", "--qdd-range", "-36,36"]
TESTS = {"slow": (SLOW, 101), "fast": (FAST, 102), "uniform": (["--friction"], 103)}
REPEATS = 10
MODELS = {
    "mean alone (consistent)": ["--kernel", "none"],
    "mean alone (--mean-consistency none)": ["--kernel", "none", "--mean-consistency", "none"],
    "mean + rbfs (CV on the residual)": ["--kernel", "rbfs", "--cv", "3"],
}


def values(test_csv, clean_csv, pred_csv, latent_csv):
    """z, z_latent, the predictive and the latent std of one prediction (all joints)."""
    th, tv = read_csv(test_csv)
    _, cv = read_csv(clean_csv)
    ph, pv = read_csv(pred_csv)
    lh, lv = read_csv(latent_csv)
    y, clean = columns(th, tv, "tau"), columns(th, cv, "tau")
    mean, sd, lat = columns(ph, pv, "tau"), columns(ph, pv, "std"), columns(lh, lv, "std")
    return {"z": (y - mean) / sd, "zl": (clean - mean) / lat, "sd": sd, "lat": lat}


def metrics(runs):
    """The metrics over the runs (training sets) of one model and test set."""
    z = np.concatenate([r["z"].ravel() for r in runs])
    zl = np.concatenate([r["zl"].ravel() for r in runs])
    sd = np.concatenate([r["sd"].ravel() for r in runs])
    lat = np.concatenate([r["lat"].ravel() for r in runs])
    return {
        "coverage": float(np.mean(np.abs(z) <= Z95)),
        "z_mean": float(np.mean(z)),
        "z_var": float(np.var(z)),
        "nlpd": float(np.mean(0.5 * np.log(2 * np.pi * sd**2) + 0.5 * z**2)),
        "zl_var": float(np.var(zl)),
        "zl_var_runs": [float(np.var(r["zl"])) for r in runs],
        "noise_std": float(np.sqrt(np.mean(sd**2 - lat**2))),
        "median_latent": float(np.median(lat)),
        "n": int(z.size),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(REPO, "out", "mean-variance"))
    parser.add_argument("--threads", type=int, default=0)
    parser.add_argument("--no-docs", action="store_true")
    args = parser.parse_args()
    cli = os.path.abspath(os.environ.get("DYNKERN", os.path.join(REPO, "build/cli/dynkern")))
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    threads = ["--threads", str(args.threads)]
    load = [os.getloadavg()[0]]
    start = time.time()

    def f(name):
        return os.path.join(out, name)

    def sim(name, flags, seed, robot_out=False):
        robot = ROBOT + ["--robot-out", f("robot.json")] if robot_out else ["--robot", f("robot.json")]
        run(["nice", cli, "simulate", *robot, "--samples", "1000", "--seed", str(seed), "--noise", str(SIGMA), *flags,
             "--out", f(name + ".csv"), "--clean-out", f(name + ".clean.csv")], f(name + ".simulate.log"))

    sim("robot", ["--friction"], 0, robot_out=True)  # the robot (and a set not used)
    for name, (flags, seed) in TESTS.items():
        sim(name, flags, seed)
    runs = {label: {name: [] for name in TESTS} for label in MODELS}
    for rep in range(REPEATS):
        sim("train", SLOW, rep + 1)
        for label, flags in MODELS.items():
            model = f("model.dkm")
            run(["nice", cli, "fit", "--data", f("train.csv"), "--robot", f("robot.json"), "--mean", "rbd",
                 "--store-variance", "--model", model, *threads, *flags], f("fit.log"))
            for name in TESTS:
                pred, latent = f(name + ".pred.csv"), f(name + ".latent.csv")
                run(["nice", cli, "predict", "--model", model, "--data", f(name + ".csv"), "--out", pred, "--std",
                     "--interval", "0.95", *threads], f("predict.log"))
                run(["nice", cli, "predict", "--model", model, "--data", f(name + ".csv"), "--out", latent, "--std",
                     "latent", *threads], f("predict.log"))
                runs[label][name].append(values(f(name + ".csv"), f(name + ".clean.csv"), pred, latent))
    results = {label: {name: metrics(r) for name, r in per.items()} for label, per in runs.items()}
    load.append(os.getloadavg()[0])

    rows = [f"Generated by `/usr/bin/python3 scripts/mean_variance_study.py` in {time.time() - start:.0f} s "
            f"(load average {load[0]:.1f}, {load[1]:.1f} on this 2-core machine, start and end; shared).",
            "",
            f"Random 7-DOF arm with friction, noise σ = {SIGMA} N·m; {REPEATS} training sets of 1000 samples of slow "
            "trajectories (seeds 1 … 10), each model fitted on each and tested on the same 1000 samples per test set; "
            f"z = (τ − mean)/std with the predictive std ({REPEATS * 7000} values per row; i.i.d. standard errors "
            "0.004 for the mean and 0.005 for the variance of z, 0.0008 for the coverage — the values of one training "
            "set share its parameter error, so the true errors are larger), z_latent = (τ_clean − mean)/latent std "
            "against the noise-free torques (its variance per training set in brackets: min – max of the "
            f"{REPEATS}; each is one draw of the parameter error, so they scatter around 1).",
            "",
            "| model | test set | 95 % coverage | mean of z | variance of z | NLPD | variance of z_latent (min – max) | "
            "noise std (true 0.05) | median latent std |",
            "|---|---|---|---|---|---|---|---|---|"]
    for label, per_test in results.items():
        for name, m in per_test.items():
            rows.append(f"| {label} | {name} | {m['coverage']:.3f} | {m['z_mean']:+.3f} | {m['z_var']:.3f} | "
                        f"{m['nlpd']:.3f} | {m['zl_var']:.2f} ({min(m['zl_var_runs']):.2f} – {max(m['zl_var_runs']):.2f}) | "
                        f"{m['noise_std']:.4f} | {m['median_latent']:.2g} |")
    rows.append("")
    for label, per_test in results.items():
        ratio = per_test["fast"]["median_latent"] / per_test["slow"]["median_latent"]
        rows.append(f"- {label}: the median latent std grows {ratio:.1f}× from the slow to the fast test set.")
    text = "\n".join(rows)
    publish(text, BEGIN, END, args.no_docs)


if __name__ == "__main__":
    main()
