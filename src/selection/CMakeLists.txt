target_sources(dynkern_core PRIVATE cv.cpp folds.cpp invariance.cpp)
# Sparse + low-rank cross-validation (docs/sparse-lowrank.md).
target_sources(dynkern_core PRIVATE sparse_lowrank_cv.cpp)
