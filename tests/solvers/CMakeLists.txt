dynkern_test(test_solvers_cholesky test_cholesky.cpp)
dynkern_test(test_lowrank test_centres.cpp test_lowrank_detail.cpp test_nystrom.cpp test_random_features.cpp)
# Forks a child per test to measure its peak memory.
dynkern_test(test_lowrank_memory test_lowrank_memory.cpp)
# Sparse + low-rank solver (Nyström + tapered residual on CHOLMOD) and its neighbour search.
dynkern_test(test_sparse_lowrank test_neighbours.cpp test_sparse_lowrank.cpp)
