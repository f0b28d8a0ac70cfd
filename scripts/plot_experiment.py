#!/usr/bin/env python3
"""Plots of a dynkern experiment directory (summary.csv -> fig1_ideal.png, fig2_friction_noise.png).

RMS and peak error (PE) against the number of joints, linear and in dB, one
line per kernel; the invariant variant (kernels ignoring q1) dashed. Error bars
span the robots' minimum and maximum. The `dynkern experiment` command runs
this script (embedded in the binary) after each run; it can also be run by hand:

    /usr/bin/python3 scripts/plot_experiment.py DIR
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"pol": "tab:red", "rbf": "tab:blue", "rbfs": "tab:green", "mkl": "tab:purple"}
FIGURES = [("ideal", "fig1_ideal.png", "Fig. 1: ideal robot dynamics (no friction, no noise)"),
           ("friction-noise", "fig2_friction_noise.png",
            "Fig. 2: friction and noise (errors against the noisy test targets)")]


def db(x):
    return 20.0 * math.log10(x) if x > 0 else float("nan")


def main(directory):
    with open(os.path.join(directory, "summary.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    for condition, name, title in FIGURES:
        sel = [r for r in rows if r["condition"] == condition]
        if not sel:
            continue
        fig, axes = plt.subplots(2, 2, figsize=(11, 8))
        series = sorted({(r["kernel"], r["variant"]) for r in sel},
                        key=lambda kv: (list(COLOURS).index(kv[0]) if kv[0] in COLOURS else 9, kv[1]))
        for kernel, variant in series:
            pts = sorted((int(r["dof"]), r) for r in sel if r["kernel"] == kernel and r["variant"] == variant)
            dofs = [d for d, _ in pts]
            style = "--" if variant == "invariant" else "-"
            label = kernel if variant == "paper" else kernel + " (ignoring q1)"
            for col, measure in enumerate(["rms", "pe"]):
                mean = [float(r[measure + "_mean"]) for _, r in pts]
                lo = [float(r[measure + "_min"]) for _, r in pts]
                hi = [float(r[measure + "_max"]) for _, r in pts]
                err = [[m - a for m, a in zip(mean, lo)], [b - m for m, b in zip(mean, hi)]]
                axes[0][col].errorbar(dofs, mean, yerr=err, fmt=style + "o", color=COLOURS.get(kernel),
                                      label=label, capsize=3, markersize=4)
                axes[1][col].plot(dofs, [db(m) for m in mean], style + "o", color=COLOURS.get(kernel),
                                  label=label, markersize=4)
        for col, measure in enumerate(["RMS", "PE"]):
            axes[0][col].set_title(f"({'ab'[col]}) {measure} error (normalised torque)")
            axes[1][col].set_title(f"({'cd'[col]}) {measure} error in dB (20 log10)")
            for row in range(2):
                ax = axes[row][col]
                ax.set_xlabel("DOF N")
                ax.grid(True, alpha=0.3)
                ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
            axes[1][col].set_ylabel("dB")
        axes[0][0].legend(fontsize=8)
        fig.suptitle(title)
        fig.tight_layout()
        out = os.path.join(directory, name)
        # Named like the C++ AtomicOutputFile temporaries (<file>.tmp.<pid of dynkern>.0),
        # so that a stale one of an interrupted run is removed by the next writer.
        tmp = out + ".tmp." + str(os.getppid()) + ".0"
        fig.savefig(tmp, dpi=110, format="png")
        os.replace(tmp, out)
        plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_experiment.py DIR")
    main(sys.argv[1])
