#!/usr/bin/env bash
# Installs what is missing (Debian packages), builds dynkern in Release and
# runs the whole test suite; then the hardening steps: the tests again under
# AddressSanitizer + UndefinedBehaviorSanitizer, and each libFuzzer target
# for a bounded time on its kept seed corpus. This is the command CI runs
# (.ci/run).
#
#   DYNKERN_FUZZ_SECONDS=20   seconds per fuzz target (0 skips fuzzing)
#   DYNKERN_SANITIZE_TESTS=1  0 skips the sanitizer build
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
jobs=$(nproc)
fuzz_seconds=${DYNKERN_FUZZ_SECONDS:-20}
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
step() { echo "== run-tests: $* ($(date -u +%T), ${SECONDS} s in)"; }

# Both builds are unity builds (CMake's UNITY_BUILD), each target's sources
# compiled as one file (batch size 0; CMake's default is batches of 8):
# Eigen's templates are instantiated once per target instead of once per
# file or batch (docs/performance.md, "CI time"). Plain builds (the README's)
# compile file by file.
unity=(-DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=0)
# Ninja schedules objects of a target while its dependencies still link, so
# both cores stay busy (make waits target by target); a build directory made
# earlier keeps its generator.
generator() {
  if [ ! -f "$1/CMakeCache.txt" ] && command -v ninja >/dev/null; then echo "-GNinja"; fi
}

step "Release build and tests"
cmake -S . -B build $(generator build) -DCMAKE_BUILD_TYPE=Release "${unity[@]}" "${launcher[@]}"
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

# Hardening: one Clang build with AddressSanitizer + UndefinedBehaviorSanitizer
# (and libFuzzer coverage) of the core layer (dynkern::core with the numerics
# and robot layers below it; the experiment layer is not built), the test
# binaries of the areas that parse files and compute — io (test_io: CSV,
# the duplicate search, atomic files), kernels (test_kernels),
# tiles (test_gram), solvers (test_solvers_cholesky: the tiled Cholesky;
# test_lowrank; test_sparse_lowrank: the CHOLMOD wrapper and the sparse +
# low-rank solver), model (test_model, test_predictor) — and the fuzz
# targets (model files, CSV, robot JSON). The library is instrumented; the
# test code is not (it links the sanitizer runtimes only: dynkern_sanitize_runtime
# in CMakeLists.txt). -O1 without debug information keeps the build and the
# run short (ASan's reports still name the functions); the CLI, experiment,
# selection and robot test binaries, the benchmarks and the package test are
# left to the Release run above (build time). LowrankMemory measures peak RSS,
# meaningless under ASan. DYNKERN_MPI is off there: OpenMPI's own allocations
# would be reported as leaks, and the build then checks the single-process
# (no MPI) variant of the library too.
hard=build-hardening
if [ "${DYNKERN_SANITIZE_TESTS:-1}" != 0 ] || [ "$fuzz_seconds" != 0 ]; then
  step "Clang ASan + UBSan build (tests and fuzz targets)"
  cmake -S . -B "$hard" $(generator "$hard") -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DDYNKERN_FUZZ=ON \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1" "${unity[@]}" \
    -DDYNKERN_BUILD_CLI=OFF -DDYNKERN_BUILD_BENCH=OFF -DDYNKERN_BUILD_EXAMPLES=OFF -DDYNKERN_MPI=OFF "${launcher[@]}"
  cmake --build "$hard" -j"$jobs" --target test_io test_kernels test_gram \
    test_solvers_cholesky test_lowrank test_sparse_lowrank test_model test_predictor fuzz_model fuzz_csv fuzz_robot
fi
export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

if [ "${DYNKERN_SANITIZE_TESTS:-1}" != 0 ]; then
  step "tests under ASan + UBSan"
  ctest --test-dir "$hard" --output-on-failure -j"$jobs" -E "_NOT_BUILT|LowrankMemory|Package"
fi

# The three fuzz targets run at the same time (3 processes on the cores,
# fuzz_seconds of wall time each; 64 s → 21 s), their outputs printed one
# after another. (The two builds at the same time were tried and rejected:
# 1398 s for both against 916 s one after the other, docs/performance.md.)
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
# Waits for background job $1 (named $2, logging to $3), prints its log and
# returns its status.
finish() {
  local status=0
  wait "$1" || status=$?
  cat "$3"
  if [ "$status" != 0 ]; then echo "== run-tests: $2 failed (exit $status)"; fi
  return "$status"
}
if [ "$fuzz_seconds" != 0 ]; then
  step "libFuzzer targets, ${fuzz_seconds} s each, at the same time"
  pids=()
  for target in model csv robot; do
    # New inputs go to a scratch directory; the kept corpus is only read.
    work=$hard/corpus-$target
    mkdir -p "$work"
    OMP_WAIT_POLICY=PASSIVE "$hard"/tests/fuzz/fuzz_$target -max_total_time="$fuzz_seconds" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$hard"/crash-$target- \
      "$work" tests/fuzz/corpus/$target > "$logs/fuzz-$target.log" 2>&1 &
    pids+=($!)
  done
  failed=0
  i=0
  for target in model csv robot; do
    finish "${pids[$i]}" "fuzz_$target" "$logs/fuzz-$target.log" || failed=1
    i=$((i + 1))
  done
  [ "$failed" = 0 ]
fi
step "all passed"
