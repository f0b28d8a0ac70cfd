# Real-time prediction: Predictor latency and its references (docs/performance.md,
# "Real-time prediction").
dynkern_bench(bench_model ${CMAKE_CURRENT_LIST_DIR}/bench_model.cpp)
