target_sources(dynkern_core PRIVATE atomic_file.cpp csv.cpp duplicates.cpp paths.cpp)
