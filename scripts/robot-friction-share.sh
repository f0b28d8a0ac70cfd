#!/usr/bin/env bash
# The friction share of random robots (docs/robot.md, "Random robots"): per joint,
# the largest |tau| without friction (the torque_scale) and the RMS friction torque
# as a percentage of it, for three robots of 1, 3 and 7 joints. Runs in a temporary
# directory; DYNKERN names the tool (default: build/cli/dynkern).
set -euo pipefail
D=$(realpath "${DYNKERN:-$(dirname "$0")/../build/cli/dynkern}")
cd "$(mktemp -d)"
trap 'rm -rf "$PWD"' EXIT
for n in 1 3 7; do for r in 1 2 3; do
  $D simulate --dof $n --robot-seed $r --seed 1 --samples 5000 --normalize --robot-out r.json --out rigid.csv
  $D simulate --dof $n --robot-seed $r --seed 1 --samples 5000 --friction --out friction.csv
  python3 - "$n" "$r" <<'PY'
import csv, json, sys
n, r = int(sys.argv[1]), sys.argv[2]
scale = json.load(open("r.json"))["torque_scale"]
rigid = list(csv.reader(open("rigid.csv")))[1:]
fric = list(csv.reader(open("friction.csv")))[1:]
out = []
for i in range(n):
    c = 3 * n + i
    f = [float(b[c]) - float(a[c]) * scale[i] for a, b in zip(rigid, fric)]
    rms = (sum(x * x for x in f) / len(f)) ** 0.5
    out.append(f"{scale[i]:.3g} N·m / {100 * rms / scale[i]:.1f} %")
print(f"N={n} robot {r}: " + ", ".join(out))
PY
done; done
