# The library's layers, bottom up (docs/design.md, "Targets"): each a target
# made of its areas, src/<area>/, whose CMakeLists.txt adds its files to the
# layer's target: target_sources(dynkern_core PRIVATE …).
include(DynkernLayer)

# core: data, kernels, the tile engine, solvers, the fitted model, selection,
# distributed runs (the communicator is in every build; MPI, ScaLAPACK and
# parallel HDF5 only with DYNKERN_MPI: src/distributed/CMakeLists.txt).
dynkern_layer(dynkern_core AREAS core io kernels tiles solvers selection model distributed)
target_link_libraries(dynkern_core PRIVATE BLAS::BLAS LAPACK::LAPACK CHOLMOD::CHOLMOD
                      $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:nanoflann::nanoflann>)

# robot: the simulator (robot models, RNEA, sampling, simulated data sets).
dynkern_layer(dynkern_robot AREAS robot DEPENDS dynkern_core)

# experiment: the paper's study over simulated robots.
dynkern_layer(dynkern_experiment AREAS experiment DEPENDS dynkern_core dynkern_robot)

# dynkern::dynkern, what find_package(dynkern) users link: every layer above.
add_library(dynkern INTERFACE)
add_library(dynkern::dynkern ALIAS dynkern)
get_property(_layers GLOBAL PROPERTY DYNKERN_LAYERS)
target_link_libraries(dynkern INTERFACE ${_layers})
install(TARGETS dynkern EXPORT dynkernTargets)
