#!/usr/bin/env bash
# The real-robot-data study of docs/real-data.md: per data set of ../shared/data, every
# kernel (pol, rbf, rbfs, mkl) with exact KRR and Nyström KRR at a few ranks (and random
# features at one feature count), each cross-validated on the training rows only, refit on
# all of them and evaluated on the test rows (normalised MSE per joint; on the SARCOS sets
# also on the test rows that are not duplicates of training rows), next to a linear
# least-squares baseline (scripts/real_data_baseline.py, numpy). Then
# scripts/real_data_report.py rewrites the tables of docs/real-data.md from the results.
#
#   scripts/real_data_study.sh [options]
#     --data-dir DIR      the shared data folder (default: ../shared/data beside the repository,
#                         else /work/shared/data)
#     --out DIR           results (default: out/real-data); one sub-folder per data set
#     --datasets a,b,...  folders of DIR (default: sarcos-ias-real,barrett-wam-ias-real,
#                         sarcos-ias-sl-simulated,barrett-wam-ias-sl-simulated)
#     --kernels a,b,...   default pol,rbf,rbfs,mkl (mkl must come after pol and rbfs)
#     --solvers a,b,...   exact, nystrom-M (M centres), rff-D (D features);
#                         default exact,nystrom-500,nystrom-1000,nystrom-2000,rff-2000
#     --folds K           cross-validation folds (default 2: see docs/real-data.md for the cost)
#     --cv-split S        fold layout of the study's runs: random (default: the protocol of the
#                         tables), contiguous or auto (fit's default)
#     --lambda-grid L     lambda grid of every run ("" = the CLI default grid); or separately:
#     --lambda-grid-exact L    exact runs (default 1e-10,1e-8,1e-6,1e-4,1e-2)
#     --lambda-grid-lowrank L  Nystrom, rff and scaling runs (default 1e-10,1e-8,1e-6,1e-4,1e-2,1)
#     --sigma-median M    rbf/rbfs sigma grid as multiples of the median heuristic
#                         (default 0.0625,0.25,1,4)
#     --threads T         default 0 (all cores)
#     --scaling-study     instead of the study: Nyström m=1000 fits of pol, rbf and rbfs with each
#                         combination of --scale-inputs and --standardize-targets (into
#                         --out/<data set>/scaling/), the measurement behind the scaling choice
#     --split-study       instead of the study: Nyström m=1000 fits of rbf and rbfs (inputs
#                         scaled, targets standardised) with random and with auto folds, --folds
#                         of them (into --out/<data set>/split/; run again with other --folds to
#                         add rows), the measurement behind fit's default --cv-split
#     --report-only       only regenerate the tables from the results in --out
#     --no-docs           do not rewrite docs/real-data.md (the report goes to --out/report.md)
#
# Every run writes <kernel>-<solver>.{fit.log,predict.log,metrics.csv} and is skipped when its
# metrics.csv exists, so an interrupted study started again with the same command only
# computes what is missing. Runs go one after another under `nice`. DYNKERN names the tool
# (default build/cli/dynkern).
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
D=$(realpath "${DYNKERN:-$repo/build/cli/dynkern}")
data_dir=""
out="out/real-data"
datasets="sarcos-ias-real,barrett-wam-ias-real,sarcos-ias-sl-simulated,barrett-wam-ias-sl-simulated"
kernels="pol,rbf,rbfs,mkl"
solvers="exact,nystrom-500,nystrom-1000,nystrom-2000,rff-2000"
folds=2
cv_split=random
split_study=0
lambda_grid_exact="1e-10,1e-8,1e-6,1e-4,1e-2"
lambda_grid_lowrank="1e-10,1e-8,1e-6,1e-4,1e-2,1"
sigma_median="0.0625,0.25,1,4"
threads=0
report_only=0
scaling_study=0
docs=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --data-dir) data_dir=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --datasets) datasets=$2; shift 2 ;;
    --kernels) kernels=$2; shift 2 ;;
    --solvers) solvers=$2; shift 2 ;;
    --folds) folds=$2; shift 2 ;;
    --cv-split) cv_split=$2; shift 2 ;;
    --split-study) split_study=1; shift ;;
    --lambda-grid) lambda_grid_exact=$2; lambda_grid_lowrank=$2; shift 2 ;;
    --lambda-grid-exact) lambda_grid_exact=$2; shift 2 ;;
    --lambda-grid-lowrank) lambda_grid_lowrank=$2; shift 2 ;;
    --sigma-median) sigma_median=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --report-only) report_only=1; shift ;;
    --scaling-study) scaling_study=1; shift ;;
    --no-docs) docs=0; shift ;;
    -h|--help) sed -n '2,41p' "$0"; exit 0 ;;
    *) echo "real_data_study.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [[ -z "$data_dir" ]]; then
  for c in "$repo/../shared/data" /work/shared/data; do
    if [[ -d "$c" ]]; then data_dir=$c; break; fi
  done
fi
[[ -d "$data_dir" ]] || { echo "real_data_study.sh: data folder not found; pass --data-dir" >&2; exit 2; }
data_dir=$(realpath "$data_dir")
mkdir -p "$out"
export OMP_WAIT_POLICY=PASSIVE

# Most frequent per-joint sigma in the CV table of a fit log (ties: the smallest).
mode_sigma() {
  awk '/^tau[0-9]+ / { c[$2]++ } END { best = ""; for (s in c) if (best == "" || c[s] > c[best] || (c[s] == c[best] && s + 0 < best + 0)) best = s; print best }' "$1"
}

run_one() {  # data-set folder, kernel, solver spec
  local ds=$1 kernel=$2 spec=$3
  local dir="$out/$ds" name="$kernel-$spec"
  local train="$data_dir/$ds/train.csv" test="$data_dir/$ds/test.csv"
  [[ -f "$dir/$name.metrics.csv" ]] && return 0
  local solver_args=()
  case "$spec" in
    exact) solver_args=(--solver exact) ;;
    nystrom-*) solver_args=(--solver nystrom --rank "${spec#nystrom-}") ;;
    rff-*) solver_args=(--solver rff --rank "${spec#rff-}") ;;
    *) echo "real_data_study.sh: unknown solver '$spec'" >&2; exit 2 ;;
  esac
  local kernel_args=(--kernel "$kernel")
  # rbf/rbfs: a sigma grid reaching further below the median heuristic than the default
  # (on these data sets the default's smallest multiple, 0.25, was often the choice).
  [[ "$kernel" == rbf || "$kernel" == rbfs ]] && kernel_args+=(--sigma-grid-median "$sigma_median")
  if [[ "$kernel" == mkl ]]; then
    # mkl's two sigmas: the ones pol and rbfs chose most often with the same solver
    # (as `dynkern experiment` does); CV then searches delta x lambda.
    local sp sr
    sp=$(mode_sigma "$dir/pol-$spec.fit.log" 2> /dev/null || true)
    sr=$(mode_sigma "$dir/rbfs-$spec.fit.log" 2> /dev/null || true)
    if [[ -z "$sp" || -z "$sr" ]]; then
      echo "  skipped $ds $name: mkl needs the pol and rbfs runs of $spec first" >&2
      return 0
    fi
    kernel_args+=(--sigma "$sp" --sigma-rbfs "$sr" --delta-grid 0.2,0.5,0.8)
  fi
  local exclude=()
  # Test rows that duplicate training rows (the SARCOS sets): also report the others.
  [[ "$ds" == sarcos-ias-* ]] && exclude=(--exclude-rows-of "$train")
  echo "[$(date -u +%H:%M:%S)] $ds: $name" >&2
  local grid_args=()
  local lambda_grid=$lambda_grid_lowrank
  [[ "$spec" == exact ]] && lambda_grid=$lambda_grid_exact
  [[ -n "$lambda_grid" ]] && grid_args=(--lambda-grid "$lambda_grid")
  if ! nice "$D" fit --data "$train" "${kernel_args[@]}" "${solver_args[@]}" --cv "$folds" --cv-split "$cv_split" \
    "${grid_args[@]}" --scale-inputs --standardize-targets --threads "$threads" --model "$dir/$name.dkm" > "$dir/$name.fit.log" \
    2> "$dir/$name.fit.err"; then
    # A failed run (e.g. no candidate numerically positive definite) is recorded, not fatal.
    echo "  failed: $(tail -n 1 "$dir/$name.fit.err")" >&2
    echo "$ds $name failed: $(tail -n 1 "$dir/$name.fit.err")" >> "$out/study.log"
    return 0
  fi
  nice "$D" predict --model "$dir/$name.dkm" --data "$test" --out "$dir/$name.pred.csv" "${exclude[@]}" \
    --threads "$threads" --metrics-out "$dir/$name.metrics.tmp" > "$dir/$name.predict.log"
  rm -f "$dir/$name.dkm" "$dir/$name.pred.csv"  # large; the logs and metrics are the record
  mv "$dir/$name.metrics.tmp" "$dir/$name.metrics.csv"
}

# One Nyström m=1000 side study run: fit on the training rows with the given
# flags, predict the test rows, keep the metrics (skipped when they exist).
side_run() {  # data-set folder, sub-folder, run name, what (for the logs), fit flags...
  local ds=$1 dir="$out/$1/$2" name=$3 what=$4
  shift 4
  [[ -f "$dir/$name.metrics.csv" ]] && return 0
  mkdir -p "$dir"
  local grid_args=()
  [[ -n "$lambda_grid_lowrank" ]] && grid_args=(--lambda-grid "$lambda_grid_lowrank")
  echo "[$(date -u +%H:%M:%S)] $ds $what: $name" >&2
  if ! nice "$D" fit --data "$data_dir/$ds/train.csv" --solver nystrom --rank 1000 --cv "$folds" "${grid_args[@]}" "$@" \
    --threads "$threads" --model "$dir/$name.dkm" > "$dir/$name.fit.log" 2> "$dir/$name.fit.err"; then
    echo "$ds $what $name failed: $(tail -n 1 "$dir/$name.fit.err")" >> "$out/study.log"
    return 0
  fi
  nice "$D" predict --model "$dir/$name.dkm" --data "$data_dir/$ds/test.csv" --out "$dir/$name.pred.csv" \
    --threads "$threads" --metrics-out "$dir/$name.metrics.tmp" > "$dir/$name.predict.log"
  rm -f "$dir/$name.dkm" "$dir/$name.pred.csv"
  mv "$dir/$name.metrics.tmp" "$dir/$name.metrics.csv"
}

scaling_one() {  # data-set folder, kernel, flags label
  local ds=$1 kernel=$2 label=$3
  local flags=(--kernel "$kernel" --cv-split "$cv_split")
  [[ "$label" == *inputs* ]] && flags+=(--scale-inputs) || flags+=(--raw)
  [[ "$label" == *targets* ]] && flags+=(--standardize-targets)
  side_run "$ds" scaling "$kernel-$label" scaling "${flags[@]}"
}

split_one() {  # data-set folder, kernel, fold layout
  local ds=$1 kernel=$2 split=$3
  side_run "$ds" split "$kernel-$split-k$folds" split --kernel "$kernel" --sigma-grid-median "$sigma_median" \
    --cv-split "$split" --scale-inputs --standardize-targets
}

if [[ $split_study -eq 1 && $report_only -eq 0 ]]; then
  echo "split study: $(date -u '+%Y-%m-%d %H:%M:%S UTC'); $(uptime)" >> "$out/study.log"
  IFS=, read -r -a ds_list <<< "$datasets"
  for ds in "${ds_list[@]}"; do
    for kernel in rbf rbfs; do
      for split in random auto; do split_one "$ds" "$kernel" "$split"; done
    done
  done
  report_only=1
fi

if [[ $scaling_study -eq 1 && $report_only -eq 0 ]]; then
  IFS=, read -r -a ds_list <<< "$datasets"
  for ds in "${ds_list[@]}"; do
    for kernel in pol rbf rbfs; do
      for label in raw inputs targets inputs+targets; do scaling_one "$ds" "$kernel" "$label"; done
    done
  done
  report_only=1
fi

if [[ $report_only -eq 0 ]]; then
  {
    echo "dynkern: $D"
    echo "started: $(date -u '+%Y-%m-%d %H:%M:%S UTC'); $(uptime)"
    echo "options: datasets=$datasets kernels=$kernels solvers=$solvers folds=$folds cv_split=$cv_split lambda_grid_exact=${lambda_grid_exact:-default} lambda_grid_lowrank=${lambda_grid_lowrank:-default} sigma_median=$sigma_median threads=$threads"
  } >> "$out/study.log"
  IFS=, read -r -a ds_list <<< "$datasets"
  IFS=, read -r -a k_list <<< "$kernels"
  IFS=, read -r -a s_list <<< "$solvers"
  for ds in "${ds_list[@]}"; do
    [[ -f "$data_dir/$ds/train.csv" && -f "$data_dir/$ds/test.csv" ]] ||
      { echo "real_data_study.sh: $data_dir/$ds has no train.csv/test.csv" >&2; exit 2; }
    mkdir -p "$out/$ds"
    # Reference point independent of dynkern: linear least squares (numpy).
    if [[ ! -f "$out/$ds/linear-ls.metrics.csv" ]]; then
      lin_args=()
      [[ "$ds" == sarcos-ias-* ]] && lin_args=(--exclude-rows-of "$data_dir/$ds/train.csv")
      nice /usr/bin/python3 "$repo/scripts/real_data_baseline.py" "$data_dir/$ds/train.csv" "$data_dir/$ds/test.csv" \
        "$out/$ds/linear-ls.metrics.csv" "${lin_args[@]}"
    fi
    for spec in "${s_list[@]}"; do
      for kernel in "${k_list[@]}"; do run_one "$ds" "$kernel" "$spec"; done
    done
    echo "finished $ds: $(date -u '+%H:%M:%S UTC'); $(uptime)" >> "$out/study.log"
  done
fi

report_args=("$out")
[[ $docs -eq 1 ]] && report_args+=(--docs "$repo/docs/real-data.md")
/usr/bin/python3 "$repo/scripts/real_data_report.py" "${report_args[@]}" > "$out/report.md"
echo "report: $out/report.md" >&2
