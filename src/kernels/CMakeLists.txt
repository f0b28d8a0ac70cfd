target_sources(dynkern PRIVATE features.cpp point_set.cpp pol.cpp rbf.cpp mkl.cpp kernel.cpp)
