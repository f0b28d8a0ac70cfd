# Kernel matrices and the tile engine (docs/performance.md, "Kernel matrices").
dynkern_bench(bench_kernels bench_kernels.cpp)
# The references call OpenBLAS and OpenMP directly and reuse the private xsimd layer.
find_package(xsimd 8 REQUIRED)
get_target_property(_xsimd_include xsimd INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(bench_kernels SYSTEM PRIVATE ${_xsimd_include})
target_link_libraries(bench_kernels PRIVATE OpenMP::OpenMP_CXX BLAS::BLAS)
