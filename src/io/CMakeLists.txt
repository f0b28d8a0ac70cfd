target_sources(dynkern PRIVATE atomic_file.cpp csv.cpp duplicates.cpp paths.cpp)
