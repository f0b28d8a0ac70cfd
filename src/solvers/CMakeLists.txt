target_sources(dynkern PRIVATE cholesky.cpp exact.cpp)
