# The installed package: `cmake --install` of this build into a temporary
# prefix, then a separate project (consumer/) that finds it with
# find_package(dynkern REQUIRED), links dynkern::dynkern, includes
# <dynkern/dynkern.hpp> and runs (docs/api.md, "Linking").
add_test(NAME Package.InstallAndConsume
  COMMAND ${CMAKE_COMMAND}
          -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-test
          -DCONFIG=$<CONFIG>
          -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.cmake)
set_tests_properties(Package.InstallAndConsume PROPERTIES TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE"
                     LABELS "package")

# Every public header is part of the umbrella header.
add_test(NAME Package.UmbrellaHeaderIsComplete
  COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_umbrella.cmake)

# Public headers include only their own and lower layers (docs/design.md, "Targets").
get_property(_layer_areas GLOBAL PROPERTY DYNKERN_LAYER_AREAS)
add_test(NAME Package.LayersIncludeOnlyLowerLayers
  COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include "-DLAYERS=${_layer_areas}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.cmake)
