# Exact KRR fit and cross-validation (docs/performance.md, "Exact KRR and cross-validation").
dynkern_bench(bench_exact bench_exact.cpp)
