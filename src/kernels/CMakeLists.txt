target_sources(dynkern_numerics PRIVATE features.cpp point_set.cpp pol.cpp rbf.cpp mkl.cpp kernel.cpp)
# xsimd (header-only) vectorises the kernel tiles; private, so it is not part
# of dynkern's interface. Only its include directory is taken: Debian's
# imported target also names xtl, which dynkern does not use.
find_package(xsimd 8 REQUIRED)
get_target_property(_xsimd_include xsimd INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(dynkern_numerics SYSTEM PRIVATE ${_xsimd_include})
