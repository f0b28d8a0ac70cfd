# Parametric identification of a 7-DOF arm from 10^5 samples (docs/identification.md, "Speed").
dynkern_bench(bench_identification ${CMAKE_CURRENT_LIST_DIR}/bench_identification.cpp)
