target_sources(dynkern_numerics PRIVATE blas.cpp cholesky.cpp cholesky_tiled.cpp exact.cpp lambda_path.cpp products.cpp variance.cpp)
# Low-rank solvers (Nyström, random features, centre selection).
target_sources(dynkern_numerics PRIVATE lowrank_detail.cpp centres.cpp nystrom.cpp)
target_sources(dynkern_numerics PRIVATE random_features.cpp feature_row.cpp)
# The random features' cos/sin use xsimd, found in src/kernels/CMakeLists.txt.
# Sparse + low-rank solver (CHOLMOD, nanoflann; docs/sparse-lowrank.md).
target_sources(dynkern_numerics PRIVATE neighbours.cpp sparse_cholesky.cpp sparse_lowrank.cpp)
