#!/usr/bin/python3
"""Tables and plots of docs/uncertainty.md from the results of scripts/uncertainty_study.py
(used by it; `uncertainty_study.py --report-only` regenerates the section)."""
import os
import re

import numpy as np

# The study's sizes (scripts/uncertainty_study.py reads them from here): small, so that the
# whole study runs in minutes on two shared cores; the GP part needs more test values for its
# z statistics and is cheap.
GP_ROWS = (1500, 1000)  # training rows, test rows
ROWS = (800, 500)  # sim, real and slow -> fast: training rows, test rows
SOLVER_LABELS = {
    "exact": "exact",
    "nystrom-300": "Nyström m=300 (DTC)",
    "rff-500": "RFF D=500",
    "sparse-lowrank-100": "sparse + low-rank m=100",
}
KERNELS = ["pol", "rbf", "rbfs", "mkl"]
TITLES = {
    "sim-ideal": "Simulated 3-DOF robot, ideal (rigid-body torques, no noise)",
    "sim-friction-noise": "Simulated 3-DOF robot, friction + noise (σ = 0.02, normalised torques)",
    "real-sarcos-ias-real": f"SARCOS arm, IAS real set ({ROWS[0]} of 13,922 train rows, {ROWS[1]} of 5,569 test rows)",
    "real-barrett-wam-ias-real": f"Barrett WAM, IAS real set ({ROWS[0]} of 12,000 train rows, {ROWS[1]} of 3,000 test rows)",
}


def variance_line(entry):
    """(s² per joint, noise std per joint) from the fit's 'variance:' line."""
    for line in entry.get("fit_log", []):
        m = re.match(r"variance: signal s\^2 ([^;]*); noise std ([^;]*);", line)
        if m:
            return [float(x) for x in m.group(1).split(",")], [float(x) for x in m.group(2).split(",")]
    return None, None


def fmt(x, digits=3):
    return f"{x:.{digits}f}"


def gp_table(results):
    rows = ["| fit | mean of z | variance of z | 95 % coverage | NLPD | nMSE | s² (true 4) | noise std (true 0.2) |",
            "|---|---|---|---|---|---|---|---|"]
    names = []
    for s, label in SOLVER_LABELS.items():
        names += [(f"{s}-true", f"{label}, true σ and λ"), (f"{s}-cvlambda", f"{label}, true σ, λ by CV")]
    names.append(("exact-cv", "exact, σ and λ by CV"))
    for name, label in names:
        e = results.get("gp", {}).get(name)
        if e is None:
            continue
        t = e["test"]
        s2, noise = variance_line(e)
        rows.append(f"| {label} | {t['z_mean']:+.3f} | {t['z_var']:.3f} | {fmt(t['coverage'])} | {t['nlpd']:.3f} | {t['nmse']:.3f} | "
                    f"{', '.join(f'{x:.3g}' for x in s2 or [])} | {', '.join(f'{x:.3g}' for x in noise or [])} |")
    return "\n".join(rows)


def sweep_table(results, part):
    runs = results.get(part, {})
    if not runs:
        return ""
    solvers = [s for s in SOLVER_LABELS if any(f"{k}-{s}" in runs for k in KERNELS)]
    rows = ["| kernel | " + " | ".join(SOLVER_LABELS[s] for s in solvers) + " |",
            "|---|" + "---|" * len(solvers)]
    for k in KERNELS:
        cells = []
        for s in solvers:
            e = runs.get(f"{k}-{s}")
            cells.append("–" if e is None else
                         f"{fmt(e['test']['coverage'], 3)} / {e['test']['nlpd']:.2f} / {e['test']['nmse']:.2g}")
        rows.append(f"| {k} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def slowfast_table(results):
    runs = results.get("slowfast", {})
    rows = ["| model | CV folds | nMSE slow | nMSE fast | median std slow | median std fast | std ratio | coverage slow | "
            "coverage fast | NLPD slow | NLPD fast |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, e in sorted(runs.items()):
        k, _, rest = name.partition("-")
        s, _, split = rest.rpartition("-")
        sl, fa = e["slow"], e["fast"]
        rows.append(f"| {k}, {SOLVER_LABELS[s]} | {split} | {sl['nmse']:.2g} | {fa['nmse']:.2g} | {sl['median_std']:.3g} | "
                    f"{fa['median_std']:.3g} | {fa['median_std'] / sl['median_std']:.1f} | {fmt(sl['coverage'])} | "
                    f"{fmt(fa['coverage'])} | {sl['nlpd']:.2f} | {fa['nlpd']:.2f} |")
    return "\n".join(rows)


def read(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def cols(h, v, prefix):
    return v[:, [i for i, x in enumerate(h) if x.startswith(prefix) and x[len(prefix):].isdigit()]]


def plots(results, out, img):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(img, exist_ok=True)
    made = []
    # 1. GP: histogram of the standardised residuals against N(0, 1).
    if "gp" in results:
        fig, ax = plt.subplots(figsize=(6, 3.5))
        th, tv = read(os.path.join(out, "gp", "test.csv"))
        grid = np.linspace(-4.5, 4.5, 200)
        for name, label in [(f"{k}-true", SOLVER_LABELS[k]) for k in list(SOLVER_LABELS)[:3]]:
            path = os.path.join(out, "gp", f"{name}.test.pred.csv")
            if not os.path.exists(path):
                continue
            ph, pv = read(path)
            z = ((cols(th, tv, "tau") - cols(ph, pv, "tau")) / cols(ph, pv, "std")).ravel()
            ax.hist(np.clip(z, -4.5, 4.5), bins=45, range=(-4.5, 4.5), density=True, histtype="step", label=label)
        ax.plot(grid, np.exp(-grid**2 / 2) / np.sqrt(2 * np.pi), "k--", label="N(0, 1)")
        ax.set_xlabel("standardised residual z = (y − mean) / std")
        ax.set_ylabel("density")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(img, "uncertainty-gp-residuals.png"), dpi=110)
        plt.close(fig)
        made.append("uncertainty-gp-residuals.png")
    # 2. Coverage of every sweep run.
    parts = [p for p in TITLES if p in results]
    if parts:
        fig, ax = plt.subplots(figsize=(7, 3.8))
        markers = dict(zip(SOLVER_LABELS, "os^D"))
        for x, part in enumerate(parts):
            for s, mk in markers.items():
                vals = [results[part][f"{k}-{s}"]["test"]["coverage"] for k in KERNELS if f"{k}-{s}" in results[part]]
                offs = np.linspace(-0.25, 0.25, len(vals)) if vals else []
                ax.scatter(x + np.asarray(offs), vals, marker=mk, label=SOLVER_LABELS[s] if x == 0 else None, s=22)
        ax.axhline(0.95, color="k", ls="--", lw=0.8)
        ax.set_xticks(range(len(parts)))
        ax.set_xticklabels([p.replace("real-", "").replace("-ias-real", "") for p in parts], fontsize=8)
        ax.set_ylabel("coverage of the 95 % interval")
        ax.legend(fontsize=7, loc="lower left")
        fig.tight_layout()
        fig.savefig(os.path.join(img, "uncertainty-coverage.png"), dpi=110)
        plt.close(fig)
        made.append("uncertainty-coverage.png")
    # 3. Slow -> fast: one joint along the test trajectories, mean ± 2 std and the measurement.
    path = os.path.join(out, "slowfast", "rbfs-exact-random.{}.pred.csv")
    if os.path.exists(path.format("fast")):
        fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
        for ax, t in zip(axes, ["slow", "fast"]):
            th, tv = read(os.path.join(out, "slowfast", t + ".csv"))
            ph, pv = read(path.format(t))
            rows = np.arange(0, ROWS[1], 10)  # trajectory 1 of 10 (interleaved)
            y, m, sd = cols(th, tv, "tau")[rows, 1], cols(ph, pv, "tau")[rows, 1], cols(ph, pv, "std")[rows, 1]
            ax.fill_between(rows / 10, m - 2 * sd, m + 2 * sd, alpha=0.3, label="mean ± 2 std")
            ax.plot(rows / 10, m, lw=1, label="mean")
            ax.plot(rows / 10, y, "k.", ms=2, label="measured")
            ax.set_ylabel(f"τ₂, {t} test")
        axes[0].legend(fontsize=7)
        axes[1].set_xlabel("sample along trajectory 1")
        fig.tight_layout()
        fig.savefig(os.path.join(img, "uncertainty-slowfast.png"), dpi=110)
        plt.close(fig)
        made.append("uncertainty-slowfast.png")
    return made


def report(results, out, img):
    made = plots(results, out, img)
    run = results.get("run", {})
    text = [f"Generated by `/usr/bin/python3 scripts/uncertainty_study.py` in {run.get('seconds', 0) / 60:.1f} min "
            f"(load average {', '.join(f'{x:.1f}' for x in run.get('load', []))} on this 2-core machine, "
            "start and end; shared)."]
    if "gp" in results:
        text += ["", "### Data drawn from a Gaussian process", "",
                 f"{GP_ROWS[0]} training and {GP_ROWS[1]} test states of a 2-joint robot (uniform q, q̇, q̈), two independent draws "
                 "of a GP with the rbf kernel (σ = 2) and signal variance 4, plus noise of variance 0.04 "
                 f"(λ = 0.01). z = (y − mean)/std on the {2 * GP_ROWS[1]} test values, with the predictive std; "
                 "a calibrated model gives mean 0 and variance 1 (i.i.d. standard errors 0.022 and 0.032; "
                 "the test errors are correlated through the posterior, so the true sampling error is larger).",
                 "", gp_table(results)]
        if "uncertainty-gp-residuals.png" in made:
            text += ["", "![standardised residuals](img/uncertainty-gp-residuals.png)"]
    for part, title in TITLES.items():
        if part in results:
            text += ["", f"### {title}", "",
                     f"Each cell: coverage of the 95 % interval / mean NLPD / nMSE, on the {ROWS[1]} test rows and all joints; "
                     "kernel parameters and λ by 3-fold CV on the training rows; – not run (random features of pol and "
                     "mkl: their CV takes minutes per run, the study is kept to minutes).", "", sweep_table(results, part)]
    if "uncertainty-coverage.png" in made:
        text += ["", "![coverage of every run](img/uncertainty-coverage.png)"]
    if "slowfast" in results:
        text += ["", "### Slow → fast", "",
                 f"A 3-DOF robot trained on {ROWS[0]} samples of 10 slow trajectories (band 0.1–1 Hz, friction, noise 0.02); tested on "
                 f"{ROWS[1]} samples of 10 other trajectories of the same kind (slow) and of the same paths at 3× speed "
                 "(band 0.3–3 Hz sampled at 30 Hz instead of 0.1–1 Hz at 10 Hz: the same positions, q̇ × 3, q̈ × 9). "
                 "std ratio: median std on the fast set over that on the slow set.", "", slowfast_table(results)]
        if "uncertainty-slowfast.png" in made:
            text += ["", "![slow and fast test trajectories](img/uncertainty-slowfast.png)"]
    return "\n".join(text)
