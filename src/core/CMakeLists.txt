target_sources(dynkern PRIVATE error.cpp threads.cpp)
