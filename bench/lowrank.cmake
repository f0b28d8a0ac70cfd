# Low-rank solvers (Nyström, random features) and their BLAS references.
dynkern_bench(bench_lowrank ${CMAKE_CURRENT_LIST_DIR}/bench_lowrank.cpp)
