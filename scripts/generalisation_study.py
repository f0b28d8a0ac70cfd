#!/usr/bin/python3
"""The generalisation study of docs/generalisation.md: kernels alone against
kernels on top of the physics mean (`fit --mean rbd`) and the mean alone
(`--kernel none`), trained on slow trajectories and tested on other motion.

    /usr/bin/python3 scripts/generalisation_study.py [--out DIR] [--quick] [--no-docs]

For each robot (robots/ur5.urdf, robots/panda.urdf) and condition (ideal:
noise-free torques with friction; noisy: friction and Gaussian noise of
0.5 N·m on every torque) it simulates (`dynkern simulate --trajectory`):

  train    n samples of 5 slow trajectories (0.05-0.5 Hz, |qd| <= 0.6 rad/s,
           |qdd| <= 1 rad/s^2, 20 samples per second)
  same     the same trajectories at later times (the training distribution)
  2x, 3x   the training samples' own paths at 2 and 3 times the speed (the
           same seed with frequencies, sampling rate and velocity range xs and
           the acceleration range xs^2: the same positions, qd xs, qdd xs^2)
  new      5 new trajectories of the training speed (another seed)
  uniform  i.i.d. states over the joint limits, |qd| <= 0.6, |qdd| <= 1

then fits on train (`--cv 3`, exact KRR, the CV driver's defaults:
contiguous folds on these time series) and scores every test set by the
normalised MSE (mean over joints of MSE_j / Var(tau_j) of that test set,
computed here from the predicted CSV). Models: pol, rbf, rbfs, mkl alone;
each with `--mean rbd` (fitted jointly, the default), rbf and rbfs also with
`--mean-fit backfit` ('~backfit'); `--mean rbd --kernel none` consistent and
`--mean-consistency none`. Then, on panda: the low-rank solvers (Nystrom
m = 200, random features D = 1000, sparse + low-rank m = 200) alone and under
the mean; a deliberately wrong URDF as the mean's robot for data of the true
one (wrong_urdfs: inertias, kinematics); a training-size sweep (ideal and
noisy: rbfs, rbfs + mean, mean alone; exact KRR up to 2000 samples, Nystrom
m = 1000 at 5000) and the real Barrett WAM set
(../shared/data/barrett-wam-ias-real with robots/wam7_ias.urdf: the first
2000 rows of its train.csv train; tests are its test.csv and the last 3000
rows of train.csv, a later stretch of the same log) follow.

Sizes are small so that the whole study runs in about ten minutes on two
shared cores: n = 500 in the tables, 100-5000 in the sweep, 2000 WAM
training rows. `--quick` uses n = 200 and skips mkl (a smoke test).
Writes DIR/results.csv, the tables of docs/generalisation.md (between its
markers) and docs/img/generalisation-*.png.
"""
import argparse
import csv
import os
import subprocess
import sys
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CLI = os.environ.get("DYNKERN", os.path.join(REPO, "build", "cli", "dynkern"))
TESTS = ["same", "2x", "3x", "new", "uniform"]
WAM_TESTS = ["test", "later"]
NOISE = {"ideal": 0.0, "noisy": 0.5}


def run(args, log=None):
    r = subprocess.run([CLI] + args, capture_output=True, text=True, env=dict(os.environ, OMP_WAIT_POLICY="PASSIVE"))
    if log:
        with open(log, "w") as f:
            f.write(r.stdout + r.stderr)
    if r.returncode != 0:
        sys.exit("dynkern %s failed: %s" % (" ".join(args), r.stderr.strip()))
    return r.stdout


def read_tau(path):
    with open(path) as f:
        header = next(csv.reader(f))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    cols = [i for i, h in enumerate(header) if h.startswith("tau")]
    return data[:, cols]


def nmse(pred, tau):
    var = tau.var(axis=0)
    return float(np.mean(((pred - tau) ** 2).mean(axis=0) / var))


def simulate(robot, out, n, seed, speed=1.0, noise=0.0, uniform=False):
    args = ["simulate", "--robot", robot, "--samples", str(n), "--seed", str(seed), "--friction", "--out", out,
            "--qd-range", "%g,%g" % (-0.6 * speed, 0.6 * speed),
            "--qdd-range", "%g,%g" % (-1.0 * speed ** 2, 1.0 * speed ** 2)]
    if noise > 0:
        args += ["--noise", str(noise)]
    if not uniform:
        args += ["--trajectory", "--trajectory-count", "5", "--trajectory-band", "%g,%g" % (0.05 * speed, 0.5 * speed),
                 "--trajectory-rate", str(20.0 * speed)]
    run(args)


def head_rows(src, dst, first, count):
    with open(src) as f:
        lines = f.readlines()
    with open(dst, "w") as f:
        f.write(lines[0])
        f.writelines(lines[1 + first:1 + first + count])


def make_sets(d, robot, n, noise):
    """train and the five test sets of one robot and condition, in d."""
    os.makedirs(d, exist_ok=True)
    if os.path.exists(os.path.join(d, "uniform.csv")):
        return
    simulate(robot, os.path.join(d, "long.csv"), 2 * n, 1, noise=noise)
    head_rows(os.path.join(d, "long.csv"), os.path.join(d, "train.csv"), 0, n)
    head_rows(os.path.join(d, "long.csv"), os.path.join(d, "same.csv"), n, n)
    for s in (2, 3):
        simulate(robot, os.path.join(d, "fast.csv"), n, 1, speed=s, noise=noise)
        os.replace(os.path.join(d, "fast.csv"), os.path.join(d, "%dx.csv" % s))
    simulate(robot, os.path.join(d, "new.csv"), n, 2, noise=noise)
    simulate(robot, os.path.join(d, "uniform.csv"), n, 3, noise=noise, uniform=True)


# Solvers other than exact KRR, by the suffix of a model name ('rbfs+rbd@rff'):
# Nystrom with m centres, random features with D features, sparse + low-rank
# with m centres (taper radius by CV, the CV driver's default grid).
SOLVERS = {
    "nystrom": ["--solver", "nystrom", "--rank", "200"],
    "nystrom1000": ["--solver", "nystrom", "--rank", "1000"],
    "rff": ["--solver", "rff", "--rank", "1000"],
    "sparse-lowrank": ["--solver", "sparse-lowrank", "--rank", "200"],
}


def model_args(name, robot):
    """fit arguments of a model name: 'rbfs', 'rbfs+rbd', 'rbd', 'rbd-ls', 'rbd-nominal'
    (the mean with --mean-prior nominal), each kernel optionally '@solver' (SOLVERS) and
    '~backfit' (--mean-fit backfit: pi identified alone, the kernel on its residual;
    without it the mean and the kernel are fitted jointly, the default)."""
    if name == "rbd":
        return ["--kernel", "none", "--mean", "rbd", "--robot", robot]
    if name == "rbd-ls":
        return ["--kernel", "none", "--mean", "rbd", "--robot", robot, "--mean-consistency", "none"]
    if name == "rbd-nominal":
        return ["--kernel", "none", "--mean", "rbd", "--robot", robot, "--mean-prior", "nominal"]
    name, _, fitting = name.partition("~")
    name, _, solver = name.partition("@")
    kernel, _, mean = name.partition("+")
    args = ["--kernel", kernel, "--cv", "3"] + SOLVERS.get(solver, [])
    if mean:
        args += ["--mean", "rbd", "--robot", robot]
    if fitting:
        args += ["--mean-fit", fitting]
    return args


def evaluate(d, name, robot, tests, train="train.csv", tag=""):
    """Fits model `name` on d/train, returns {test: nMSE}; `tag` prefixes the file names."""
    model = os.path.join(d, tag + name + ".dkm")
    t0 = time.time()
    run(["fit", "--data", os.path.join(d, train), "--model", model] + model_args(name, robot),
        log=os.path.join(d, tag + name + ".fit.log"))
    fit_seconds = time.time() - t0
    scores = {}
    for t in tests:
        data = os.path.join(d, t + ".csv")
        pred = os.path.join(d, tag + name + "-" + t + ".pred.csv")
        run(["predict", "--model", model, "--data", data, "--out", pred])
        scores[t] = nmse(read_tau(pred), read_tau(data))
    return scores, fit_seconds


def fmt(x):
    return "%.2g" % x if x < 100 else "%.0f" % x


def table(rows, tests, key_name):
    out = ["| %s | %s | fit (s) |" % (key_name, " | ".join(tests)), "|---|" + "---|" * (len(tests) + 1)]
    for key, scores, seconds in rows:
        out.append("| %s | %s | %s |" % (key, " | ".join(fmt(scores[t]) for t in tests),
                                         "" if seconds is None else "%.1f" % seconds))
    return "\n".join(out)


def noise_floor(d, noise, tests):
    """The nMSE of the noise-free torques on each test set: sigma^2 / Var(tau_j), mean over joints."""
    return {t: float(np.mean(noise ** 2 / read_tau(os.path.join(d, t + ".csv")).var(axis=0))) for t in tests}


def plot(results, path, n):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    robots = sorted({r[0] for r in results})
    fig, axes = plt.subplots(len(robots), 2, figsize=(11, 3.6 * len(robots)), squeeze=False)
    for i, robot in enumerate(robots):
        for k, cond in enumerate(NOISE):
            ax = axes[i][k]
            rows = [r for r in results if r[0] == robot and r[1] == cond]
            for _, _, name, scores, _ in rows:
                style = "-" if "+" in name else ("--" if name.startswith("rbd") else ":")
                ax.semilogy(TESTS, [max(scores[t], 1e-16) for t in TESTS], style, marker="o", label=name)
            ax.set_title("%s, %s (n = %d; values below 1e-16 drawn at 1e-16)" % (robot, cond, n), fontsize=9)
            ax.set_ylabel("nMSE")
            ax.grid(True, which="both", alpha=0.3)
    axes[0][1].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def plot_sweep(sweep, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for k, cond in enumerate(NOISE):
        ax = axes[k]
        # One line per model: the kernels' n = 5000 point is Nystrom (m = 1000).
        for name in sorted({s[2].partition("@")[0] for s in sweep}):
            pts = sorted((s[1], s[3]["new"]) for s in sweep if s[0] == cond and s[2].partition("@")[0] == name)
            ax.loglog([p[0] for p in pts], [max(p[1], 1e-16) for p in pts], marker="o", label=name)
        ax.set_title("panda, %s: nMSE on new trajectories\n(kernels at n = 5000: Nystrom, m = 1000; "
                     "below 1e-16 drawn at 1e-16)" % cond, fontsize=9)
        ax.set_xlabel("training samples")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def plot_wrong(rows, path, n):
    """rows: (condition, label, scores) of the wrong-URDF table."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for k, cond in enumerate(NOISE):
        ax = axes[k]
        for c, label, scores in rows:
            if c != cond:
                continue
            style = ":" if "true" in label else ("--" if "alone" in label else "-")
            ax.semilogy(TESTS, [max(scores[t], 1e-16) for t in TESTS], style, marker="o", label=label)
        ax.set_title("panda, %s (n = %d): the mean with a wrong URDF\n(values below 1e-16 drawn at 1e-16)" % (cond, n),
                     fontsize=9)
        ax.set_ylabel("nMSE")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def wam_study(out, data_dir, n):
    d = os.path.join(out, "wam")
    os.makedirs(d, exist_ok=True)
    # train.csv is a time series (consecutive rows close): its first n rows
    # train, its last 3000 rows are a later stretch of the log ("later");
    # test.csv is the published test split (a random split of the same pool).
    head_rows(os.path.join(data_dir, "train.csv"), os.path.join(d, "train.csv"), 0, n)
    head_rows(os.path.join(data_dir, "train.csv"), os.path.join(d, "later.csv"), 9000, 3000)
    with open(os.path.join(data_dir, "test.csv")) as src, open(os.path.join(d, "test.csv"), "w") as dst:
        dst.write(src.read())
    robot = os.path.join(REPO, "robots", "wam7_ias.urdf")
    rows = []
    for name in ["rbf", "rbfs", "rbf+rbd", "rbfs+rbd", "rbf+rbd~backfit", "rbfs+rbd~backfit", "rbd", "rbd-ls"]:
        scores, seconds = evaluate(d, name, robot, WAM_TESTS)
        rows.append((name, scores, seconds))
        print("wam %-10s test nMSE %s later %s (%.1f s)" % (name, fmt(scores["test"]), fmt(scores["later"]), seconds),
              flush=True)
    return rows


def wrong_urdfs(out):
    """Two deliberately wrong copies of robots/panda.urdf: 'inertia' (every link
    mass x1.3, every centre of mass shifted by +2 cm along its link's x axis)
    and 'kinematics' (the upper arm 3 cm longer: joint 3's origin at y = -0.346 m
    instead of -0.316 m). The data stay simulated from the true URDF."""
    import re
    text = open(os.path.join(REPO, "robots", "panda.urdf")).read()
    inertia = re.sub(r'<mass value="([-0-9.e]+)"/>', lambda m: '<mass value="%.9g"/>' % (1.3 * float(m.group(1))), text)
    inertia = re.sub(r'(<inertial>\s*<origin xyz=")([-0-9.e]+)',
                     lambda m: m.group(1) + "%.9g" % (float(m.group(2)) + 0.02), inertia)
    kinematics = text.replace('<origin xyz="0 -0.316 0"', '<origin xyz="0 -0.346 0"', 1)
    assert inertia != text and kinematics != text
    paths = {}
    for name, body in [("inertia", inertia), ("kinematics", kinematics)]:
        paths[name] = os.path.join(out, "panda-wrong-%s.urdf" % name)
        with open(paths[name], "w") as f:
            f.write(body)
    return paths


# Models run with each wrong URDF as the mean's robot.
WRONG_MODELS = {"inertia": ["rbd", "rbd-nominal", "rbfs+rbd"], "kinematics": ["rbd", "rbfs+rbd"]}
# Solvers under the mean (panda): the kernel alone and on the mean's residual.
SOLVER_MODELS = ["rbfs@nystrom", "rbfs+rbd@nystrom", "rbfs@rff", "rbfs+rbd@rff", "rbfs@sparse-lowrank",
                 "rbfs+rbd@sparse-lowrank"]


def replace_between(text, tag, body):
    start, end = "<!-- %s -->" % tag, "<!-- /%s -->" % tag
    a, b = text.index(start) + len(start), text.index(end)
    return text[:a] + "\n" + body + "\n" + text[b:]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", default=os.path.join(REPO, "out", "generalisation"))
    p.add_argument("--quick", action="store_true")
    p.add_argument("--no-docs", action="store_true")
    p.add_argument("--data-dir", default=None)
    a = p.parse_args()
    n = 200 if a.quick else 500
    kernels = ["pol", "rbf", "rbfs"] + ([] if a.quick else ["mkl"])
    names = kernels + [k + "+rbd" for k in kernels] + [k + "+rbd~backfit" for k in ["rbf", "rbfs"]] + ["rbd", "rbd-ls"]
    started = time.time()
    load_start = os.getloadavg()[0]
    results = []
    for robot in ["ur5", "panda"]:
        urdf = os.path.join(REPO, "robots", robot + ".urdf")
        for cond, noise in NOISE.items():
            d = os.path.join(a.out, robot, cond)
            make_sets(d, urdf, n, noise)
            for name in names:
                scores, seconds = evaluate(d, name, urdf, TESTS)
                results.append((robot, cond, name, scores, seconds))
                print("%s %s %-9s %s (%.1f s)" % (robot, cond, name, " ".join("%s %s" % (t, fmt(scores[t])) for t in TESTS),
                                                    seconds), flush=True)
    urdf = os.path.join(REPO, "robots", "panda.urdf")
    solvers, wrong = [], []
    for cond in NOISE:
        d = os.path.join(a.out, "panda", cond)
        for name in SOLVER_MODELS:
            scores, seconds = evaluate(d, name, urdf, TESTS)
            solvers.append((cond, name, scores, seconds))
            print("solver %s %-24s %s (%.1f s)" % (cond, name, " ".join(fmt(scores[t]) for t in TESTS), seconds), flush=True)
        for kind, path in wrong_urdfs(a.out).items():
            for name in WRONG_MODELS[kind]:
                scores, seconds = evaluate(d, name, path, TESTS, tag="wrong-%s-" % kind)
                wrong.append((cond, kind, name, scores, seconds))
                print("wrong %s %s %-12s %s (%.1f s)" % (cond, kind, name, " ".join(fmt(scores[t]) for t in TESTS), seconds),
                      flush=True)
    sweep = []
    for cond, noise in NOISE.items():
        for size in ([100, 200] if a.quick else [100, 300, 1000, 2000, 5000]):
            d = os.path.join(a.out, "sweep", cond, str(size))
            make_sets(d, urdf, size, noise)
            # Exact KRR with CV up to 2000 samples; Nystrom with m = 1000 above (exact CV at 5000 would take
            # several minutes per model on this machine).
            large = size > 2000
            for name in ["rbfs", "rbfs+rbd", "rbd"]:
                run_name = name + "@nystrom1000" if large and name != "rbd" else name
                scores, seconds = evaluate(d, run_name, urdf, ["new", "3x"])
                sweep.append((cond, size, run_name, scores, seconds))
                print("sweep %s n=%d %-9s new %s 3x %s" % (cond, size, run_name, fmt(scores["new"]), fmt(scores["3x"])),
                      flush=True)
    data_dir = a.data_dir or next((p for p in [os.path.join(REPO, "..", "shared", "data"), "/work/shared/data"]
                                   if os.path.isdir(os.path.join(p, "barrett-wam-ias-real"))), None)
    wam = wam_study(a.out, os.path.join(data_dir, "barrett-wam-ias-real"), 1000 if a.quick else 2000) if data_dir else []
    elapsed = time.time() - started

    with open(os.path.join(a.out, "results.csv"), "w") as f:
        w = csv.writer(f)
        w.writerow(["robot", "condition", "model", "train_size"] + TESTS + ["fit_seconds"])
        for robot, cond, name, scores, seconds in results:
            w.writerow([robot, cond, name, n] + [scores[t] for t in TESTS] + [seconds])
        for cond, size, name, scores, seconds in sweep:
            w.writerow(["panda-sweep", cond, name, size, "", "", scores["3x"], scores["new"], "", seconds])
        for cond, name, scores, seconds in solvers:
            w.writerow(["panda-solvers", cond, name, n] + [scores[t] for t in TESTS] + [seconds])
        for cond, kind, name, scores, seconds in wrong:
            w.writerow(["panda-wrong-" + kind, cond, name, n] + [scores[t] for t in TESTS] + [seconds])
    if a.no_docs:
        return
    img = os.path.join(REPO, "docs", "img")
    os.makedirs(img, exist_ok=True)
    plot(results, os.path.join(img, "generalisation-tests.png"), n)
    plot_sweep(sweep, os.path.join(img, "generalisation-sizes.png"))
    doc_path = os.path.join(REPO, "docs", "generalisation.md")
    doc = open(doc_path).read()
    tables = []
    for robot in ["ur5", "panda"]:
        for cond in NOISE:
            rows = [(name, s, sec) for r, c, name, s, sec in results if r == robot and c == cond]
            if NOISE[cond] > 0:
                rows.append(("noise floor σ²/Var", noise_floor(os.path.join(a.out, robot, cond), NOISE[cond], TESTS), None))
            tables.append("**%s, %s** (n = %d training samples; nMSE per test set)\n\n%s" %
                          (robot, cond, n, table(rows, TESTS, "model")))
    doc = replace_between(doc, "tables", "\n\n".join(tables))
    sweep_rows = [("%s, n = %d, %s" % (c, size, name), sc, sec) for c, size, name, sc, sec in sweep]
    doc = replace_between(doc, "sweep", table(sweep_rows, ["new", "3x"], "panda"))
    exact = {(c, name): sc for r, c, name, sc, _ in results if r == "panda"}
    solver_rows = []
    for cond in NOISE:
        for kernel in ["rbfs", "rbfs+rbd"]:
            solver_rows.append(("%s, %s (exact)" % (cond, kernel), exact[(cond, kernel)], None))
            solver_rows += [("%s, %s" % (cond, name), sc, sec) for c, name, sc, sec in solvers
                            if c == cond and name.partition("@")[0] == kernel]
    doc = replace_between(doc, "solvers", table(solver_rows, TESTS, "panda, n = %d" % n))
    wrong_rows = []
    for cond in NOISE:
        wrong_rows.append(("%s, true URDF, rbd" % cond, exact[(cond, "rbd")], None))
        wrong_rows.append(("%s, true URDF, rbfs+rbd" % cond, exact[(cond, "rbfs+rbd")], None))
        wrong_rows.append(("%s, rbfs alone" % cond, exact[(cond, "rbfs")], None))
        wrong_rows += [("%s, wrong %s, %s" % (cond, kind, name), sc, sec) for c, kind, name, sc, sec in wrong if c == cond]
    doc = replace_between(doc, "wrong", table(wrong_rows, TESTS, "panda, n = %d" % n))
    plot_wrong([(label.split(", ")[0], label.partition(", ")[2], sc) for label, sc, _ in wrong_rows],
               os.path.join(img, "generalisation-wrong-urdf.png"), n)
    doc = replace_between(doc, "wam", table(wam, WAM_TESTS, "model") if wam else "(the WAM data were not found)")
    doc = replace_between(doc, "runtime", "The run that wrote these tables took %.0f s (load average at the start: %.1f, "
                          "at the end: %.1f, on 2 cores shared with other sessions)." % (elapsed, load_start, os.getloadavg()[0]))
    open(doc_path, "w").write(doc)


if __name__ == "__main__":
    main()
