target_sources(dynkern PRIVATE gram.cpp)
