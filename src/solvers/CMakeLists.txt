target_sources(dynkern PRIVATE cholesky.cpp cholesky_tiled.cpp)
