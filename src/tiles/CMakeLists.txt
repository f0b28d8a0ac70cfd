target_sources(dynkern_core PRIVATE gram.cpp)
