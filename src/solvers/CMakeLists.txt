target_sources(dynkern PRIVATE cholesky.cpp exact.cpp lambda_path.cpp)
# Low-rank solvers (Nyström, random features, centre selection).
target_sources(dynkern PRIVATE lowrank_detail.cpp centres.cpp nystrom.cpp)
target_sources(dynkern PRIVATE random_features.cpp)
# xsimd (header-only, private) vectorises the random features' cos/sin.
find_package(xsimd 8 REQUIRED)
get_target_property(_xsimd_include xsimd INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(dynkern SYSTEM PRIVATE ${_xsimd_include})
