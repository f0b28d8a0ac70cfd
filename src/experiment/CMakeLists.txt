target_sources(dynkern PRIVATE experiment.cpp)
