#!/usr/bin/python3
"""Tables of docs/real-data.md from the results of scripts/real_data_study.sh.

    real_data_report.py OUT_DIR [--docs docs/real-data.md]

Reads OUT_DIR/<data set>/<kernel>-<solver>.{metrics.csv,fit.log,predict.log}, prints the
tables as Markdown and, with --docs, replaces the part of that file between the lines
<!-- BEGIN GENERATED TABLES --> and <!-- END GENERATED TABLES --> with them (when OUT_DIR
holds study runs), and the part between <!-- BEGIN SPLIT TABLE --> and <!-- END SPLIT TABLE -->
with the table of the fold-layout runs (real_data_study.sh --split-study) when it holds those.
Only the standard library is used.
"""
import csv
import os
import re
import sys

KERNELS = ["pol", "rbf", "rbfs", "mkl", "linear"]
BEGIN = "<!-- BEGIN GENERATED TABLES -->"
END = "<!-- END GENERATED TABLES -->"
SPLIT_BEGIN = "<!-- BEGIN SPLIT TABLE -->"
SPLIT_END = "<!-- END SPLIT TABLE -->"
TITLES = {
    "sarcos-ias-real": "SARCOS arm, IAS real set (13,922 train / 5,569 test)",
    "barrett-wam-ias-real": "Barrett WAM, IAS real set (12,000 train / 3,000 test)",
    "sarcos-ias-sl-simulated": "SARCOS, IAS SL-simulated set (14,904 train / 5,520 test) — simulated",
    "barrett-wam-ias-sl-simulated": "Barrett WAM, IAS SL-simulated set (12,000 train / 3,000 test) — simulated",
}


def solver_key(spec):
    """exact first, then Nyström by rank, then random features by D."""
    if spec == "exact":
        return (0, 0)
    if spec == "ls":
        return (3, 0)
    kind, _, m = spec.partition("-")
    return (1 if kind == "nystrom" else 2, int(m))


def solver_label(spec):
    if spec == "exact":
        return "exact"
    if spec == "ls":
        return "least squares (numpy)"
    kind, _, m = spec.partition("-")
    return f"Nyström m={m}" if kind == "nystrom" else f"RFF D={m}"


def read_run(folder, name):
    metrics = {}
    with open(os.path.join(folder, name + ".metrics.csv"), newline="") as f:
        for row in csv.DictReader(f):
            metrics.setdefault(row["subset"], {})[row["joint"]] = row
    run = {"metrics": metrics, "fit_s": None, "predict_us": None, "chosen": []}
    fit_log = os.path.join(folder, name + ".fit.log")
    if os.path.exists(fit_log):
        text = open(fit_log).read()
        m = re.search(r"^time: read ([0-9.]+) s, fit ([0-9.]+) s", text, re.M)
        if m:
            run["fit_s"] = float(m.group(2))
        run["chosen"] = [line.split() for line in text.splitlines() if re.match(r"^tau\d+ ", line)]
    pred_log = os.path.join(folder, name + ".predict.log")
    if os.path.exists(pred_log):
        m = re.search(r"\(([0-9.]+) us per sample\)", open(pred_log).read())
        if m:
            run["predict_us"] = float(m.group(1))
    return run


def fmt(x, digits=3):
    if x is None:
        return "—"
    if x == 0 or (1e-3 <= abs(x) < 1e4):
        return f"{x:.{digits}g}"
    return f"{x:.{digits - 1}e}"


def value(text):
    """A metrics-file number; None for an empty field (an nMSE without a target variance)."""
    return None if text == "" else float(text)


def pct(x):
    """x in %, 3 significant digits (tiny values in e-notation)."""
    if x is None:
        return "—"
    v = 100 * x
    return f"{v:.3g}" if v == 0 or abs(v) >= 1e-3 else f"{v:.2e}"


def dataset_tables(folder, ds):
    names = [f[: -len(".metrics.csv")] for f in os.listdir(folder) if f.endswith(".metrics.csv")]
    runs = {}
    for n in names:
        kernel, _, spec = n.partition("-")
        runs[(kernel, spec)] = read_run(folder, n)
    if not runs:
        return []
    specs = sorted({s for _, s in runs}, key=solver_key)
    has_unique = any("not-in-reference" in r["metrics"] for r in runs.values())
    order = [(k, s) for s in specs for k in KERNELS if (k, s) in runs]
    dof = len([j for j in next(iter(runs.values()))["metrics"]["all"] if j != "mean"])
    out = [f"### {TITLES.get(ds, ds)}", ""]
    any_run = next(iter(runs.values()))
    n_all = int(any_run["metrics"]["all"]["mean"]["n"])
    line = f"nMSE in % (3 significant digits; MSE / variance of the test targets, per joint, then averaged over the {dof} joints) on all {n_all} test rows"
    if has_unique:
        n_u = int(any_run["metrics"]["not-in-reference"]["mean"]["n"])
        line += f"; *unique* = on the {n_u} test rows that are not exact copies of a training row (normalised by their own variance)"
    out += [line + ". Fit = cross-validation + refit, wall-clock seconds; predict = µs per test sample (batch).", ""]
    head = "| kernel | solver | " + " | ".join(f"J{j}" for j in range(1, dof + 1)) + " | mean |"
    if has_unique:
        head += " mean, unique |"
    head += " fit s | predict µs |"
    out += [head, "|" + "---|" * (head.count("|") - 1)]
    for k, s in order:
        r = runs[(k, s)]
        a = r["metrics"]["all"]
        cells = [k, solver_label(s)] + [pct(value(a[str(j)]["nmse"])) for j in range(1, dof + 1)]
        cells.append("**" + pct(value(a["mean"]["nmse"])) + "**")
        if has_unique:
            u = r["metrics"].get("not-in-reference")
            cells.append(pct(value(u["mean"]["nmse"])) if u else "—")
        cells += [fmt(r["fit_s"]), fmt(r["predict_us"])]
        out.append("| " + " | ".join(cells) + " |")
    out.append("")
    if has_unique:
        out += ["Per joint on the unique test rows (nMSE in %):", ""]
        head = "| kernel | solver | " + " | ".join(f"J{j}" for j in range(1, dof + 1)) + " | mean |"
        out += [head, "|" + "---|" * (head.count("|") - 1)]
        for k, s in order:
            u = runs[(k, s)]["metrics"].get("not-in-reference")
            if not u:
                continue
            cells = [k, solver_label(s)] + [pct(value(u[str(j)]["nmse"])) for j in range(1, dof + 1)]
            cells.append(pct(value(u["mean"]["nmse"])))
            out.append("| " + " | ".join(cells) + " |")
        out.append("")
    # Raw-unit MSE of the best run (for the literature that quotes MSE, not nMSE).
    best = min([ks for ks in order if ks[0] != "linear"] or order, key=lambda ks: float(runs[ks]["metrics"]["all"]["mean"]["nmse"] or "inf"))
    a = runs[best]["metrics"]["all"]
    out += [f"Raw test MSE per joint (torque units²) of the run with the lowest mean nMSE ({best[0]}, {solver_label(best[1])}): "
            + ", ".join(fmt(float(a[str(j)]["mse"])) for j in range(1, dof + 1))
            + f"; mean over the joints {fmt(float(a['mean']['mse']))}.", ""]
    # Chosen hyper-parameters of the exact runs.
    exact = [(k, s) for k, s in order if s == "exact" and runs[(k, s)]["chosen"]]
    if exact:
        out += ["Hyper-parameters chosen by cross-validation (exact runs; per joint J1…J7):", ""]
        out += ["| kernel | σ | σ_rbfs | δ | λ |", "|---|---|---|---|---|"]
        for k, s in exact:
            rows = runs[(k, s)]["chosen"]
            if k == "mkl":
                sig = ", ".join(fmt(float(r[1])) for r in rows)
                sr = ", ".join(fmt(float(r[2])) for r in rows)
                de = ", ".join(fmt(float(r[3])) for r in rows)
                la = ", ".join(fmt(float(r[4])) for r in rows)
            else:
                sig = ", ".join(fmt(float(r[1])) for r in rows)
                sr = de = ""
                la = ", ".join(fmt(float(r[2])) for r in rows)
            out.append(f"| {k} | {sig} | {sr} | {de} | {la} |")
        out.append("")
    return out


SCALINGS = ["raw", "inputs", "targets", "inputs+targets"]


def scaling_table(folder, ds):
    """Mean test nMSE of the Nyström m=1000 scaling runs (real_data_study.sh --scaling-study)."""
    sub = os.path.join(folder, "scaling")
    if not os.path.isdir(sub):
        return []
    out = [f"#### Input scaling and target standardisation: {TITLES.get(ds, ds)}", "",
           "Mean test nMSE in % (all test rows), Nyström m = 1000, 2-fold CV over the default σ grids "
           "and the λ grid of the low-rank runs (default 10⁻¹⁰ … 1); "
           "*inputs* = `--scale-inputs`, *targets* = `--standardize-targets`, *raw* = neither.", "",
           "| kernel | " + " | ".join(SCALINGS) + " |", "|---|" + "---|" * len(SCALINGS)]
    for k in ["pol", "rbf", "rbfs"]:
        cells = []
        for lab in SCALINGS:
            path = os.path.join(sub, f"{k}-{lab}.metrics.csv")
            if os.path.exists(path):
                with open(path, newline="") as f:
                    rows = [r for r in csv.DictReader(f) if r["subset"] == "all" and r["joint"] == "mean"]
                cells.append(pct(value(rows[0]["nmse"])))
            else:
                cells.append("—")
        out.append(f"| {k} | " + " | ".join(cells) + " |")
    return out + [""]


SPLITS = ["random", "auto"]


def split_table(root, order):
    """Test nMSE and chosen λ of the fold-layout runs (real_data_study.sh --split-study)."""
    rows = []
    for ds in order:
        sub = os.path.join(root, ds, "split")
        if not os.path.isdir(sub):
            continue
        folds = sorted({int(f.rsplit("-k", 1)[1].split(".")[0]) for f in os.listdir(sub) if f.endswith(".metrics.csv")})
        for k in ["rbf", "rbfs"]:
            for K in folds:
                cells = []
                for lab in SPLITS:
                    name = f"{k}-{lab}-k{K}"
                    if not os.path.exists(os.path.join(sub, name + ".metrics.csv")):
                        cells += ["—", "—", "—"]
                        continue
                    run = read_run(sub, name)
                    mean = run["metrics"]["all"]["mean"]
                    log = open(os.path.join(sub, name + ".fit.log")).read()
                    m = re.search(r"^folds: (\w+)", log, re.M)
                    lambdas = sorted({float(c[2]) for c in run["chosen"]})
                    lam = fmt(lambdas[0], 2) if len(lambdas) == 1 else f"{fmt(lambdas[0], 2)} … {fmt(lambdas[-1], 2)}"
                    cells += [m.group(1) if m else "?", lam, pct(value(mean["nmse"]))]
                title = TITLES.get(ds, ds).split(" (")[0]
                rows.append(f"| {title} | {k} | {K} | " + " | ".join(cells) + " |")
    if not rows:
        return []
    return ["Nyström m = 1000, inputs scaled, targets standardised, K-fold CV over the σ grid of the study "
            "and the λ grid of the low-rank runs; refit on all training rows; mean test nMSE in % "
            "(all test rows). *folds* is what `--cv-split` used (auto: what it detected); "
            "λ the range of the joints' choices.", "",
            "| data set | kernel | K | `random`: folds | λ | nMSE % | `auto`: folds | λ | nMSE % |",
            "|---|---|---|---|---|---|---|---|---|"] + rows + [""]


def replace_block(doc, begin, end, text, docs):
    if begin not in doc or end not in doc:
        raise SystemExit(f"{docs}: markers {begin} / {end} not found")
    head, rest = doc.split(begin, 1)
    _, tail = rest.split(end, 1)
    return head + begin + "\n" + text + "\n" + end + tail


def main(argv):
    if len(argv) < 2 or argv[1].startswith("-"):
        sys.stderr.write(__doc__)
        return 2
    root = argv[1]
    docs = None
    if len(argv) == 4 and argv[2] == "--docs":
        docs = argv[3]
    elif len(argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    order = list(TITLES) + sorted(d for d in os.listdir(root) if d not in TITLES)
    lines = []
    studied = False
    for ds in order:
        folder = os.path.join(root, ds)
        if os.path.isdir(folder):
            studied = studied or any(f.endswith(".metrics.csv") for f in os.listdir(folder))
            lines += dataset_tables(folder, ds)
            lines += scaling_table(folder, ds)
    split = split_table(root, order)
    log = os.path.join(root, "study.log")
    if os.path.exists(log):
        lines += ["Study log (`study.log`: start, options, machine load):", "", "```"]
        lines += open(log).read().rstrip("\n").splitlines() + ["```", ""]
    text = "\n".join(lines)
    print(text)
    print("\n".join(split))
    if docs:
        doc = open(docs).read()
        if studied:
            doc = replace_block(doc, BEGIN, END, text, docs)
        if split:
            doc = replace_block(doc, SPLIT_BEGIN, SPLIT_END, "\n".join(split), docs)
        with open(docs + ".tmp", "w") as f:
            f.write(doc)
        os.replace(docs + ".tmp", docs)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
