target_sources(dynkern_core PRIVATE cv.cpp cv_grid.cpp folds.cpp invariance.cpp sparse_lowrank_cv.cpp)
