# dynkern_layer(<name> AREAS <area>... [DEPENDS <layer>...]): one layer of the
# library (docs/design.md, "Targets"), a library target <name> =
# dynkern_<layer>, exported and aliased as dynkern::<layer>, made of the areas
# src/<area>/ (each added here; its CMakeLists.txt adds its files with
# target_sources(<name> PRIVATE …) and its private dependencies with
# target_link_libraries(<name> PRIVATE …)). A layer's public headers
# include/dynkern/<area>/ may include only headers of its own and lower
# layers (checked by the test Package.LayersIncludeOnlyLowerLayers, which
# reads the DYNKERN_LAYER_AREAS property set here). Every layer gets the same settings:
# C++20, the public include/ and private src/ directories, the Eigen
# definitions of docs/design.md ("Eigen alignment", "Determinism"), OpenMP,
# the internal flag targets, fuzzing coverage and the install rule. The
# aggregate dynkern::dynkern (src/CMakeLists.txt) links every layer made here.
function(dynkern_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "AREAS;DEPENDS")
  string(REGEX REPLACE "^dynkern_" "" layer ${name})
  add_library(${name})
  add_library(dynkern::${layer} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${layer} POSITION_INDEPENDENT_CODE ON)
  target_compile_features(${name} PUBLIC cxx_std_20)
  target_include_directories(${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
           $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>  # the generated <dynkern/version.hpp>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  # The library may be compiled with wider vectors than its users: one Eigen
  # allocation alignment on both sides keeps heap blocks interchangeable.
  # Eigen's own threading is off: dynkern decides what runs in parallel.
  target_compile_definitions(${name} PUBLIC EIGEN_MAX_ALIGN_BYTES=64 PRIVATE EIGEN_DONT_PARALLELIZE)
  target_link_libraries(${name}
    PUBLIC Eigen3::Eigen ${arg_DEPENDS}
    PRIVATE OpenMP::OpenMP_CXX $<BUILD_INTERFACE:dynkern_warnings> $<BUILD_INTERFACE:dynkern_arch>
            $<BUILD_INTERFACE:dynkern_sanitize>)
  if(DYNKERN_FUZZ)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link)  # coverage for the fuzzers
  endif()
  install(TARGETS ${name} EXPORT dynkernTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  set_property(GLOBAL APPEND PROPERTY DYNKERN_LAYERS ${name})
  list(JOIN arg_AREAS "," areas)
  set_property(GLOBAL APPEND PROPERTY DYNKERN_LAYER_AREAS "${layer}=${areas}")
  foreach(area ${arg_AREAS})
    add_subdirectory(${area})
  endforeach()
endfunction()
