target_sources(dynkern_numerics PRIVATE atomic_file.cpp csv.cpp duplicates.cpp paths.cpp)
