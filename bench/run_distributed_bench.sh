#!/usr/bin/env bash
# Distributed benchmarks of docs/distributed.md, "Measured", in one run:
#   - the pass's sum: MPI_Allreduce against dynkern's rank-order sum, and
#     whether MPI_Allreduce's result is the rank-order sum bit for bit;
#   - Nyström fit, n = 10^6 (or $NYSTROM_N), m = 2000, at equal total cores:
#     one process with 2 threads (no mpirun) against mpirun -np 2 with 1
#     thread each, and -np 4 oversubscribed (4 ranks on the 2 cores);
#   - Cholesky of an n = 20,000 (or $CHOLESKY_N) kernel matrix: dynkern's
#     tiled Cholesky on one process (2 threads) against ScaLAPACK's pdpotrf
#     on mpirun -np 2 (1 thread each) and -np 1 (2 BLAS threads).
#
# usage: bench/run_distributed_bench.sh BUILD_DIR [--write-docs]
# With --write-docs the table replaces the block between the
# "distributed-bench" markers of docs/distributed.md.
# OpenMPI refuses to run as root unless told; set OMPI_ALLOW_RUN_AS_ROOT=1
# and OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 yourself if you must.
set -euo pipefail
build=$(cd "${1:?build dir}" && pwd)
write_docs=${2:-}
here=$(cd "$(dirname "$0")" && pwd)
bench="$build/bench/bench_distributed"
n_nystrom=${NYSTROM_N:-1000000}
n_cholesky=${CHOLESKY_N:-20000}
repeats=${REPEATS:-1}
out=$(mktemp)
trap 'rm -f "$out"' EXIT

run() {  # run THREADS LAUNCH... -- ARGS: one line of key=value pairs
  local threads=$1
  shift
  OMP_NUM_THREADS=$threads OPENBLAS_NUM_THREADS=$threads OMP_WAIT_POLICY=PASSIVE "$@" | tail -n 1 | tee -a "$out"
}
mpi() { echo mpirun -np "$1" --oversubscribe --bind-to none; }

echo "# load before: $(uptime)" | tee -a "$out"
for p in 2 4; do
  run 1 $(mpi $p) "$bench" allreduce --doubles 2015014 --repeats 9
done
run 2 "$bench" nystrom --n "$n_nystrom" --m 2000 --repeats "$repeats"
run 1 $(mpi 2) "$bench" nystrom --n "$n_nystrom" --m 2000 --repeats "$repeats"
run 1 $(mpi 4) "$bench" nystrom --n "$n_nystrom" --m 2000 --repeats "$repeats"
run 2 "$bench" cholesky --single --n "$n_cholesky" --repeats "$repeats"
run 1 $(mpi 2) "$bench" cholesky --n "$n_cholesky" --repeats "$repeats"
run 2 $(mpi 1) "$bench" cholesky --n "$n_cholesky" --repeats "$repeats"
echo "# load after: $(uptime)" | tee -a "$out"

if [[ "$write_docs" == "--write-docs" ]]; then
  /usr/bin/python3 "$here/distributed_table.py" "$out" "$here/../docs/distributed.md"
fi
