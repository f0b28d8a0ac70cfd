target_sources(dynkern PRIVATE cv.cpp folds.cpp)
