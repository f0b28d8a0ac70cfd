# Dense Cholesky factorization and solves (docs/performance.md, "Cholesky factorization").
dynkern_bench(bench_solvers bench_solvers.cpp)
