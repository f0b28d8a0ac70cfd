#!/usr/bin/env python3
"""Plot of a dynkern rank study (rank_study.csv -> rank_study.png).

Test RMS error and kernel approximation error against the rank, log-log, one
line per solver (and centre rule, taper radius); the band spans the repeats'
minimum and maximum, the dashed line is the exact solver's test RMS. The
`dynkern rank-study` command runs this script (embedded in the binary) after
each study; it can also be run by hand:

    /usr/bin/python3 scripts/plot_rank_study.py DIR/rank_study.csv DIR/rank_study.png
"""
import csv
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(csv_path, png_path):
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    groups = defaultdict(lambda: defaultdict(list))
    exact = None
    for r in rows:
        if r["solver"] == "exact":
            exact = float(r["test_rms"])
            continue
        key = r["solver"] if r["centres"] == "none" else r["solver"] + " / " + r["centres"]
        if r.get("taper_radius"):
            key += " r=" + r["taper_radius"]
        groups[key][int(r["rank"])].append((float(r["test_rms"]), float(r["kernel_rel_error"])))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for key in sorted(groups):
        ranks = sorted(groups[key])
        for ax, k in zip(axes, (0, 1)):
            mean = [sum(v[k] for v in groups[key][m]) / len(groups[key][m]) for m in ranks]
            lo = [min(v[k] for v in groups[key][m]) for m in ranks]
            hi = [max(v[k] for v in groups[key][m]) for m in ranks]
            line, = ax.plot(ranks, mean, marker="o", label=key)
            ax.fill_between(ranks, lo, hi, color=line.get_color(), alpha=0.15)
    if exact is not None:
        axes[0].axhline(exact, color="k", linestyle="--", label="exact KRR")
    for ax, title in zip(axes, ("test RMS error", "kernel error ||K - K~||_F / ||K||_F")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("rank (centres m / features D)")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend()
    fig.tight_layout()
    # Named like the C++ AtomicOutputFile temporaries (<file>.tmp.<pid of dynkern>.0),
    # so that a stale one of an interrupted run is removed by the next writer.
    tmp = png_path + ".tmp." + str(os.getppid()) + ".0"
    fig.savefig(tmp, dpi=110, format="png")
    os.replace(tmp, png_path)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: plot_rank_study.py RANK_STUDY_CSV PNG")
    main(sys.argv[1], sys.argv[2])
