target_sources(dynkern PRIVATE cholesky.cpp exact.cpp lambda_path.cpp)
