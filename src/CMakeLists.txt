# The library's layers, bottom up (docs/design.md, "Targets"): each a target
# made of its areas, src/<area>/, whose CMakeLists.txt adds its files to the
# layer's target: target_sources(dynkern_<layer> PRIVATE …).
include(DynkernLayer)

# numerics: data, kernels, the tile engine, the solvers, distributed runs (the
# communicator is in every build; MPI, ScaLAPACK and parallel HDF5 only with
# DYNKERN_MPI: src/distributed/CMakeLists.txt).
dynkern_layer(dynkern_numerics AREAS core io kernels tiles solvers distributed)
target_link_libraries(dynkern_numerics PRIVATE BLAS::BLAS LAPACK::LAPACK CHOLMOD::CHOLMOD
                      $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:nanoflann::nanoflann>)

# robot: robot models (URDF, JSON), RNEA, the regressor, the simulator, and
# parametric identification.
dynkern_layer(dynkern_robot AREAS robot identification DEPENDS dynkern_numerics)

# core: the fitted model (a list of parts, one of them the rigid-body mean,
# which needs the robot), fitting, selection.
dynkern_layer(dynkern_core AREAS selection model DEPENDS dynkern_numerics dynkern_robot)
target_link_libraries(dynkern_core PRIVATE BLAS::BLAS LAPACK::LAPACK $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)

# experiment: the paper's study over simulated robots.
dynkern_layer(dynkern_experiment AREAS experiment DEPENDS dynkern_core dynkern_robot)

# dynkern::dynkern, what find_package(dynkern) users link: every layer above.
add_library(dynkern INTERFACE)
add_library(dynkern::dynkern ALIAS dynkern)
get_property(_layers GLOBAL PROPERTY DYNKERN_LAYERS)
target_link_libraries(dynkern INTERFACE ${_layers})
install(TARGETS dynkern EXPORT dynkernTargets)
