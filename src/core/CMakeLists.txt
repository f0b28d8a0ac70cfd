target_sources(dynkern PRIVATE error.cpp metrics.cpp threads.cpp)
