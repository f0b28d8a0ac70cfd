include(GoogleTest)

# The library target the tests of tests/<area>/ link: the layer of src/<area>/
# (cmake/DynkernLayer.cmake), so that a build of core tests (the sanitizer
# step of scripts/run-tests.sh) compiles no other layer; directories that are
# no library area (cli, experiment's command test, package) link everything.
function(dynkern_test_layer area out)
  set(layer dynkern::dynkern)
  get_property(entries GLOBAL PROPERTY DYNKERN_LAYER_AREAS)
  foreach(entry ${entries})
    string(REPLACE "=" ";" parts "${entry}")
    list(GET parts 0 name)
    list(GET parts 1 areas)
    string(REPLACE "," ";" areas "${areas}")
    if(area IN_LIST areas)
      set(layer dynkern::${name})
    endif()
  endforeach()
  set(${out} ${layer} PARENT_SCOPE)
endfunction()

# dynkern_test(<name> <sources>...): one GoogleTest binary, registered with
# ctest test by test. Tests see the private src/ headers too (white-box checks).
function(dynkern_test name)
  add_executable(${name} ${ARGN})
  get_filename_component(area ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  dynkern_test_layer(${area} layer)
  target_link_libraries(${name} PRIVATE ${layer} GTest::gtest GTest::gtest_main
                        dynkern_warnings dynkern_arch dynkern_sanitize_runtime)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
  # The test code itself (naive references, fixtures, assertions) is compiled
  # at -O1 in optimised builds: a quarter less compile time, the largest share
  # of a cold CI build. The library under test keeps the build type's flags
  # (-O3 in Release). GCC 12 at -O1 warns inside its own AVX-512 headers
  # ("'__Y' is used uninitialized", _mm512_undefined_pd) when Eigen's packet
  # code is inlined: a false positive, silenced for the tests only.
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>
                         $<$<CXX_COMPILER_ID:GNU>:-Wno-uninitialized>)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "DYNKERN_CLI=$<$<TARGET_EXISTS:dynkern_cli>:$<TARGET_FILE:dynkern_cli>>"
               ENVIRONMENT_MODIFICATION "OMP_WAIT_POLICY=set:PASSIVE")
endfunction()

# One directory per library area (tests/<area>/ mirrors src/<area>/).
foreach(area core io kernels tiles solvers selection robot identification model cli experiment package distributed)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
