#!/usr/bin/env bash
# Whole-process timings of the exact solver next to scikit-learn in the same
# run (docs/performance.md, "Exact KRR and cross-validation"):
#   1. `dynkern fit` (CSV reading included) vs KernelRidge.fit, n = 1000, 2000, 5000, N = 7;
#   2. `dynkern fit --cv 3` over 4 sigma x 6 lambda (rbfs) vs GridSearchCV(KernelRidge), n = 5000.
# usage: bench/run_exact_bench.sh BUILD_DIR WORK_DIR [REPEATS]   (medians of REPEATS runs)
set -euo pipefail
build=$(cd "${1:?build dir}" && pwd)
work=${2:?work dir}
mkdir -p "$work"
work=$(cd "$work" && pwd)
repeats=${3:-3}
dk="$build/cli/dynkern"
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
export OMP_WAIT_POLICY=PASSIVE
cd "$work"
if [[ ! -f train5000.csv ]]; then
  "$dk" simulate --dof 7 --robot-seed 1 --seed 10 --samples 5000 --friction --normalize --noise 0.05 \
    --robot-out robot7.json --out train5000.csv > /dev/null
  head -n 1001 train5000.csv > train1000.csv
  head -n 2001 train5000.csv > train2000.csv
fi

median() { sort -g | sed -n "$(((repeats + 1) / 2))p"; }
time_cmd() {  # median wall seconds of a command
  for ((r = 0; r < repeats; ++r)); do
    /usr/bin/time -f "%e" -o time.txt "$@" > out.txt 2>&1 || { cat out.txt; exit 1; }
    cat time.txt
  done | median
}
time_py() {  # median of the seconds a python reference prints
  for ((r = 0; r < repeats; ++r)); do "$py" "$here/sklearn_exact.py" "$@"; done | median
}

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-44s %10s %10s %8s\n' "configuration" "dynkern_s" "sklearn_s" "ratio"
for n in 1000 2000 5000; do
  for kernel in rbf rbfs; do
    d=$(time_cmd "$dk" fit --data train$n.csv --kernel $kernel --sigma 20 --lambda 1e-4 --model m.dkm)
    s=$(time_py fit train$n.csv $kernel 20 1e-4)
    printf '%-44s %10s %10s %8.1f\n' "fit $kernel n=$n (whole process)" "$d" "$s" "$(echo "$s / $d" | bc -l)"
  done
done
sigmas=5,20,80,320
lambdas=1e-8,1e-6,1e-4,1e-3,1e-2,1e-1
for path in pcg refactor; do
  d=$(time_cmd "$dk" fit --data train5000.csv --kernel rbfs --cv 3 --sigma-grid $sigmas --lambda-grid $lambdas \
    --lambda-path $path --model cv.dkm)
  grep -E "cross-validation" out.txt | sed 's/^/  /' >&2
  if [[ $path == pcg ]]; then s=$(time_py cv train5000.csv $sigmas $lambdas 3); fi
  printf '%-44s %10s %10s %8.1f\n' "cv 3 folds, 4 sigma x 6 lambda, $path" "$d" "$s" "$(echo "$s / $d" | bc -l)"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
