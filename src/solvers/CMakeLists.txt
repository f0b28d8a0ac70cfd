target_sources(dynkern PRIVATE cholesky.cpp exact.cpp)
# Low-rank solvers (Nyström, random features, centre selection).
target_sources(dynkern PRIVATE lowrank_detail.cpp centres.cpp nystrom.cpp)
