target_sources(dynkern_numerics PRIVATE error.cpp memory.cpp metrics.cpp progress.cpp random.cpp resources.cpp
               symmetric_eigen.cpp threads.cpp)
# Random conversions must not depend on FMA availability (docs/design.md, Determinism).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/random.cpp TARGET_DIRECTORY dynkern_numerics
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
