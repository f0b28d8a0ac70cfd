# Sparse + low-rank solver (CHOLMOD factorization and solves, neighbour search) and its references.
dynkern_bench(bench_sparse ${CMAKE_CURRENT_LIST_DIR}/bench_sparse.cpp)
