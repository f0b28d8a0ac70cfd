target_sources(dynkern_numerics PRIVATE gram.cpp)
