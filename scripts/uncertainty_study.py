#!/usr/bin/python3
"""The calibration study of docs/uncertainty.md: is the predictive variance of every solver
calibrated? Drives the dynkern CLI (fit --store-variance, predict --std --interval 0.95),
computes the metrics with numpy, draws the plots with matplotlib, and rewrites the part of
docs/uncertainty.md between <!-- BEGIN STUDY --> and <!-- END STUDY -->.

    /usr/bin/python3 scripts/uncertainty_study.py [--out out/uncertainty] [--threads T]
                                                  [--data-dir DIR] [--report-only] [--no-docs]

Four parts, each on its own data:
  gp        data drawn from a Gaussian process with a known kernel (rbf, sigma = 2, signal
            variance 4, noise variance 0.04) on 2-joint states: every solver fitted with the
            true hyper-parameters, and exact KRR with cross-validated ones. Standardised test
            residuals z = (y - mean) / std must have mean 0 and variance 1.
  sim       a simulated 3-joint robot, ideal and with friction + noise (simulate --normalize):
            each kernel and solver cross-validated (3 folds) on ROWS[0] = 800 rows, tested on 500.
  real      the real SARCOS and Barrett WAM sets of DIR (default ../shared/data beside the
            repository, else /work/shared/data): 800 training rows and 500 test rows drawn
            (fixed seed) from their train and test files, the same fits.
  slowfast  a 3-joint robot trained on slow trajectories (simulate --trajectory), tested on the same kind of
            motion (another seed) and at 3x speed: the same paths with qd x3, qdd x9.
Metrics per run, on the test rows and all joints: coverage of the 95 % predictive interval,
the mean negative log predictive density (NLPD, in torque units), mean and variance of z,
and the nMSE of the mean. Every run keeps its files in OUT/<part>/ and is skipped when its
metrics exist, so a rerun only computes what is missing. DYNKERN names the tool (default
build/cli/dynkern).
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import uncertainty_report  # noqa: E402  (the tables, the plots, the sizes)
from uncertainty_report import GP_ROWS, ROWS  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BEGIN = "<!-- BEGIN STUDY -->"
END = "<!-- END STUDY -->"
KERNELS = ["pol", "rbf", "rbfs", "mkl"]
# name -> fit flags (--cv runs choose the kernel parameters and lambda)
SOLVERS = {
    "exact": [],
    "nystrom-300": ["--solver", "nystrom", "--rank", "300"],
    "rff-500": ["--solver", "rff", "--rank", "500"],
    "sparse-lowrank-100": ["--solver", "sparse-lowrank", "--rank", "100"],
}
Z95 = 1.959963984540054
# Random features of pol and mkl are left out of the sim and real sweeps: their CV (pol's
# map, mkl's three-parameter grid) takes minutes per run, the rest of the sweep seconds.
SLOW_RFF = ("pol", "mkl")


def run(cmd, log):
    """Runs a CLI command; its output goes to `log`; fails loudly."""
    with open(log, "w") as f:
        p = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT)
    if p.returncode != 0:
        sys.exit(f"uncertainty_study: '{' '.join(cmd)}' failed, see {log}")


def publish(text, begin, end, no_docs):
    """Prints `text` (no_docs), or puts it between the lines `begin` and `end` of docs/uncertainty.md."""
    if no_docs:
        print(text)
        return
    doc = os.path.join(REPO, "docs", "uncertainty.md")
    body = open(doc).read()
    a, b = body.index(begin) + len(begin), body.index(end)
    open(doc, "w").write(body[:a] + "\n" + text + "\n" + body[b:])
    print(f"wrote {doc}")


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def write_csv(path, header, values):
    np.savetxt(path, values, delimiter=",", header=",".join(header), comments="", fmt="%.17g")


def columns(header, values, prefix):
    idx = [i for i, h in enumerate(header) if h.startswith(prefix) and h[len(prefix):].isdigit()]
    return values[:, idx]


def metrics(test_csv, pred_csv):
    """Coverage, NLPD, z statistics and nMSE of a `predict --std --interval 0.95` output."""
    th, tv = read_csv(test_csv)
    ph, pv = read_csv(pred_csv)
    y = columns(th, tv, "tau")
    mean, sd = columns(ph, pv, "tau"), columns(ph, pv, "std")
    lo, hi = columns(ph, pv, "lo"), columns(ph, pv, "hi")
    z = (y - mean) / sd
    nlpd = 0.5 * np.log(2 * np.pi * sd**2) + 0.5 * z**2
    return {
        "coverage": float(np.mean((y >= lo) & (y <= hi))),
        "nlpd": float(np.mean(nlpd)),
        "z_mean": float(np.mean(z)),
        "z_var": float(np.var(z)),
        "nmse": float(np.mean(np.mean((y - mean) ** 2, axis=0) / np.var(y, axis=0))),
        "rows": int(y.shape[0]),
        "median_std": float(np.median(sd)),
    }


class Study:
    def __init__(self, args):
        self.out = os.path.abspath(args.out)
        self.cli = os.path.abspath(os.environ.get("DYNKERN", os.path.join(REPO, "build/cli/dynkern")))
        self.threads = str(args.threads)
        self.results = {}
        self.path = os.path.join(self.out, "results.json")
        if os.path.exists(self.path):
            self.results = json.load(open(self.path))

    def dk(self, *args):
        return ["nice", self.cli, *args]

    def save(self):
        json.dump(self.results, open(self.path, "w"), indent=1, sort_keys=True)

    def fit_predict(self, part, name, train, tests, flags):
        """Fits `train` with `flags`, predicts every test set: results[part][name][test]."""
        folder = os.path.join(self.out, part)
        os.makedirs(folder, exist_ok=True)
        done = self.results.get(part, {}).get(name)
        if done is not None and all(t in done for t in tests):
            return done
        model = os.path.join(folder, name + ".dkm")
        start = time.time()
        run(self.dk("fit", "--data", train, "--model", model, "--store-variance", "--threads", self.threads, *flags),
            os.path.join(folder, name + ".fit.log"))
        entry = {"fit_s": time.time() - start}
        for tname, tpath in tests.items():
            pred = os.path.join(folder, f"{name}.{tname}.pred.csv")
            run(self.dk("predict", "--model", model, "--data", tpath, "--out", pred, "--std", "--interval", "0.95",
                        "--threads", self.threads), os.path.join(folder, f"{name}.{tname}.predict.log"))
            entry[tname] = metrics(tpath, pred)
        entry["fit_log"] = open(os.path.join(folder, name + ".fit.log")).read().splitlines()[-8:]
        os.remove(model)  # the factors are large; the predictions are kept
        self.results.setdefault(part, {})[name] = entry
        self.save()
        return entry

    # ---- gp ----
    def gp(self):
        folder = os.path.join(self.out, "gp")
        os.makedirs(folder, exist_ok=True)
        train, test = os.path.join(folder, "train.csv"), os.path.join(folder, "test.csv")
        if not os.path.exists(test):
            draw_gp(train, test)
        # The true sigma and lambda; then lambda by CV (sigma true), then both by CV (exact).
        # Sparse + low-rank always cross-validates its taper radius (--cv with one-value grids).
        for name, flags in SOLVERS.items():
            sparse = name.startswith("sparse")
            true = (["--cv", "3", "--raw", "--sigma-grid", "2", "--lambda-grid", "0.01"] if sparse
                    else ["--sigma", "2", "--lambda", "0.01"])
            self.fit_predict("gp", name + "-true", train, {"test": test}, ["--kernel", "rbf", *true, *flags])
            self.fit_predict("gp", name + "-cvlambda", train, {"test": test},
                             ["--kernel", "rbf", "--cv", "3", "--raw", "--sigma-grid", "2", *flags])
        self.fit_predict("gp", "exact-cv", train, {"test": test}, ["--kernel", "rbf", "--cv", "3", "--raw"])

    # ---- sim and real ----
    def sweep(self, part, train, test):
        for kernel in KERNELS:
            for name, flags in SOLVERS.items():
                if name.startswith("rff") and kernel in SLOW_RFF:
                    continue
                self.fit_predict(part, f"{kernel}-{name}", train, {"test": test},
                                 ["--kernel", kernel, "--cv", "3", "--seed", "1", *flags])

    def sim(self):
        for variant, flags in {"ideal": [], "friction-noise": ["--friction", "--noise", "0.02"]}.items():
            folder = os.path.join(self.out, "sim-" + variant)
            os.makedirs(folder, exist_ok=True)
            train, test, robot = (os.path.join(folder, f) for f in ("train.csv", "test.csv", "robot.json"))
            if not os.path.exists(test):
                run(self.dk("simulate", "--dof", "3", "--robot-seed", "3", "--samples", str(ROWS[0]), "--seed", "1",
                            "--normalize", "--robot-out", robot, "--out", train, *flags), os.path.join(folder, "sim.log"))
                run(self.dk("simulate", "--robot", robot, "--samples", str(ROWS[1]), "--seed", "2", "--normalize", "--out",
                            test, *flags), os.path.join(folder, "sim-test.log"))
            self.sweep("sim-" + variant, train, test)

    def real(self, data_dir):
        for name in ["sarcos-ias-real", "barrett-wam-ias-real"]:
            folder = os.path.join(self.out, "real-" + name)
            os.makedirs(folder, exist_ok=True)
            train, test = os.path.join(folder, "train.csv"), os.path.join(folder, "test.csv")
            if not os.path.exists(test):
                rng = np.random.default_rng(0)
                for src, dst, n in (("train", train, ROWS[0]), ("test", test, ROWS[1])):
                    path = [os.path.join(data_dir, name, f) for f in os.listdir(os.path.join(data_dir, name))
                            if f.endswith(".csv") and src in f and "hyper" not in f][0]
                    header, values = read_csv(path)
                    rows = np.sort(rng.choice(values.shape[0], size=min(n, values.shape[0]), replace=False))
                    write_csv(dst, header, values[rows])
            self.sweep("real-" + name, train, test)

    # ---- slow -> fast ----
    def slowfast(self):
        folder = os.path.join(self.out, "slowfast")
        os.makedirs(folder, exist_ok=True)
        files = {k: os.path.join(folder, k + ".csv") for k in ("train", "slow", "fast")}
        robot = os.path.join(folder, "robot.json")
        # 10 Hz sampling: ROWS[0] / 10 samples (8 s) per training trajectory, so that each one
        # covers several periods; the fast set is the same paths at 3x the frequencies and the rate.
        base = ["--trajectory", "--trajectory-count", "10", "--friction", "--noise", "0.02", "--normalize"]
        slow = ["--trajectory-rate", "10"]
        fast = ["--trajectory-band", "0.3,3", "--trajectory-rate", "30", "--qd-range", "-6,6", "--qdd-range", "-36,36"]
        if not os.path.exists(files["fast"]):
            run(self.dk("simulate", "--dof", "3", "--robot-seed", "5", "--samples", str(ROWS[0]), "--seed", "1",
                        "--robot-out", robot, "--out", files["train"], *base, *slow), os.path.join(folder, "sim.log"))
            run(self.dk("simulate", "--robot", robot, "--samples", str(ROWS[1]), "--seed", "2", "--out", files["slow"], *base, *slow),
                os.path.join(folder, "sim-slow.log"))
            run(self.dk("simulate", "--robot", robot, "--samples", str(ROWS[1]), "--seed", "2", "--out", files["fast"], *base,
                        *fast), os.path.join(folder, "sim-fast.log"))
        tests = {"slow": files["slow"], "fast": files["fast"]}
        # Folds: random (what --cv-split auto picks: the trajectories are interleaved row by row)
        # and contiguous (three windows of time across all trajectories).
        for split in ["random", "contiguous"]:
            for kernel in ["rbfs", "mkl"]:
                for name in ["exact", "nystrom-300", "sparse-lowrank-100"]:
                    self.fit_predict("slowfast", f"{kernel}-{name}-{split}", files["train"], tests,
                                     ["--kernel", kernel, "--cv", "3", "--cv-split", split, "--seed", "1",
                                      *SOLVERS[name]])


def draw_gp(train, test, seed=7):
    """GP_ROWS two-joint states, two independent GP draws with the rbf kernel of SPEC §2."""
    rng = np.random.default_rng(seed)
    n, N = sum(GP_ROWS), 2
    X = np.column_stack([rng.uniform(-np.pi, np.pi, (n, N)), rng.uniform(-2, 2, (n, N)), rng.uniform(-4, 4, (n, N))])
    sq = np.sum(X**2, axis=1)
    K = np.exp(-np.maximum(sq[:, None] + sq[None, :] - 2 * X @ X.T, 0) / (2 * 2.0))
    L = np.linalg.cholesky(4.0 * K + 1e-8 * np.eye(n))
    F = L @ rng.standard_normal((n, N))
    Y = F + np.sqrt(0.04) * rng.standard_normal((n, N))
    header = [f"{p}{j}" for p in ("q", "qd", "qdd", "tau") for j in range(1, N + 1)]
    write_csv(train, header, np.column_stack([X[:GP_ROWS[0]], Y[:GP_ROWS[0]]]))
    write_csv(test, header, np.column_stack([X[GP_ROWS[0]:], Y[GP_ROWS[0]:]]))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="out/uncertainty")
    p.add_argument("--threads", default=0, type=int)
    p.add_argument("--data-dir", default="")
    p.add_argument("--parts", default="gp,sim,real,slowfast")
    p.add_argument("--report-only", action="store_true")
    p.add_argument("--no-docs", action="store_true")
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    study = Study(args)
    if not args.report_only:
        data_dir = args.data_dir or next((d for d in (os.path.join(REPO, "..", "shared", "data"), "/work/shared/data")
                                          if os.path.isdir(d)), "")
        load = [os.getloadavg()[0]]
        start = time.time()
        parts = args.parts.split(",")
        if "gp" in parts:
            study.gp()
        if "sim" in parts:
            study.sim()
        if "real" in parts and data_dir:
            study.real(data_dir)
        if "slowfast" in parts:
            study.slowfast()
        load.append(os.getloadavg()[0])
        study.results.setdefault("run", {})
        study.results["run"]["seconds"] = study.results["run"].get("seconds", 0) + time.time() - start
        study.results["run"]["load"] = load
        study.save()
    text = uncertainty_report.report(study.results, study.out, os.path.join(REPO, "docs", "img"))
    publish(text, BEGIN, END, args.no_docs)


if __name__ == "__main__":
    main()
