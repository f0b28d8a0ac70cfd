#!/usr/bin/env python3
"""Test RMS against peak memory and fit time for the rank-study CSV files of
docs/sparse-lowrank.md. usage: plot.py OUT.png LABEL=rank_study.csv ..."""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

out = sys.argv[1]
fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
markers = {"exact": "*", "nystrom": "o", "rff": "s", "sparse-lowrank": "^"}
for arg, style in zip(sys.argv[2:], ["-", "--", ":"]):
    label, path = arg.split("=", 1)
    groups = defaultdict(list)
    for r in csv.DictReader(open(path)):
        key = r["solver"] + (" r=" + r["taper_radius"] if r.get("taper_radius") else "")
        groups[key].append((float(r["peak_rss_kib"]) / 1024, float(r["fit_seconds"]), float(r["test_rms"]), int(r["rank"])))
    for key in sorted(groups):
        pts = sorted(groups[key], key=lambda p: p[3])
        m = markers[key.split(" ")[0]]
        for ax, x in zip(axes, (0, 1)):
            ax.plot([p[x] for p in pts], [p[2] for p in pts], style, marker=m, label=label + ": " + key)
for ax, name in zip(axes, ("peak memory (MiB)", "fit time (s)")):
    ax.set_xscale("log")
    ax.set_xlabel(name)
    ax.set_ylabel("test RMS")
    ax.grid(True, which="both", alpha=0.3)
axes[1].legend(fontsize=7)
fig.suptitle("7-DOF, n = 50,000: markers along a line are ranks 200, 400, 800, 1600")
fig.tight_layout()
fig.savefig(out, dpi=110)
