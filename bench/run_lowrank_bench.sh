#!/usr/bin/env bash
# Whole-process timings of `dynkern fit --solver nystrom|rff` next to
# scikit-learn's Nystroem + Ridge and RBFSampler + Ridge on the same CSV
# files, in the same run (docs/performance.md, "Low-rank solvers").
#
# usage: bench/run_lowrank_bench.sh BUILD_DIR WORK_DIR [REPEATS [BIG_REPEATS]]
# (medians of REPEATS runs at n = 20,000 and of BIG_REPEATS at n >= 100,000)
# Data: a random 7-DOF robot from `dynkern simulate` (friction + noise).
set -euo pipefail
build=$(cd "${1:?build dir}" && pwd)
work=${2:?work dir}
mkdir -p "$work"
work=$(cd "$work" && pwd)
repeats=${3:-3}
big_repeats=${4:-1}
dk="$build/cli/dynkern"
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
mkdir -p "$work"
cd "$work"

sigma=4
lambda=1e-3
if [[ ! -f train1m.csv ]]; then
  "$dk" simulate --dof 7 --robot-seed 1 --seed 10 --samples 1000000 --friction --normalize --noise 0.05 \
    --robot-out robot7.json --out train1m.csv > /dev/null
  "$dk" simulate --robot robot7.json --seed 11 --samples 10000 --friction --normalize --noise 0.05 \
    --out test.csv > /dev/null
  head -n 20001 train1m.csv > train20k.csv
  head -n 100001 train1m.csv > train100k.csv
fi

# median of the repeats: prints "wall_s peak_kib" of a command
measure() {
  local walls=() peaks=()
  for ((r = 0; r < repeats; ++r)); do
    /usr/bin/time -f "%e %M" -o time.txt "$@" > out.txt 2>&1 || { cat out.txt; exit 1; }
    read -r w p < time.txt
    walls+=("$w"); peaks+=("$p")
  done
  local mw mp
  mw=$(printf '%s\n' "${walls[@]}" | sort -g | sed -n "$(((repeats + 1) / 2))p")
  mp=$(printf '%s\n' "${peaks[@]}" | sort -g | sed -n "$(((repeats + 1) / 2))p")
  echo "$mw $mp"
}

rms_of() {  # test RMS of a dynkern model
  "$dk" predict --model "$1" --data test.csv --out pred.csv | awk '$1 == "all" {print $2}'
}

printf '%-34s %9s %10s %10s\n' "configuration" "wall_s" "peak_MiB" "test_rms"
row() { printf '%-34s %9s %10.0f %10s\n' "$1" "$2" "$(echo "$3 / 1024" | bc -l)" "$4"; }

for cfg in "nystrom 20k 1000" "rff 20k 1000"; do
  set -- $cfg
  solver=$1 n=$2 rank=$3
  read -r w p < <(measure "$dk" fit --data train$n.csv --kernel rbfs --sigma $sigma --lambda $lambda \
    --solver $solver --rank $rank --model m.dkm)
  dk_w=$w
  row "dynkern $solver n=$n rank=$rank" "$w" "$p" "$(rms_of m.dkm)"
  read -r w p < <(measure $py "$here/sklearn_lowrank.py" $solver train$n.csv test.csv $sigma $lambda $rank)
  sk_line=$(cat out.txt)
  row "sklearn $solver n=$n rank=$rank" "$w" "$p" "$(echo "$sk_line" | cut -d, -f7)"
  echo "  sklearn in-process: read $(echo "$sk_line" | cut -d, -f4) s, fit $(echo "$sk_line" | cut -d, -f5) s;" \
       "whole-process ratio sklearn/dynkern = $(echo "$w / $dk_w" | bc -l | cut -c1-5)"
done

repeats=$big_repeats
read -r w p < <(measure $py "$here/sklearn_lowrank.py" nystrom train100k.csv test.csv $sigma $lambda 2000)
row "sklearn nystrom n=100k m=2000" "$w" "$p" "$(cut -d, -f7 out.txt)"
for cfg in "nystrom 100k 2000 auto" "nystrom 100k 2000 whitened" "nystrom 100k 2000 normal" "nystrom 1m 1000 auto"; do
  set -- $cfg
  read -r w p < <(measure "$dk" fit --data train$2.csv --kernel rbfs --sigma $sigma --lambda $lambda \
    --solver $1 --rank $3 --nystrom-formulation $4 --model m.dkm)
  row "dynkern $1 n=$2 m=$3 ($4)" "$w" "$p" "$(rms_of m.dkm)"
done
