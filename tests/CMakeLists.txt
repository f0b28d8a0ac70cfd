include(GoogleTest)

# dynkern_test(<name> <sources>...): one GoogleTest binary, registered with
# ctest test by test. Tests see the private src/ headers too (white-box checks).
function(dynkern_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE dynkern::dynkern GTest::gtest GTest::gtest_main
                        dynkern_warnings dynkern_arch dynkern_sanitize)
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
foreach(area core io kernels tiles solvers selection robot model cli experiment package distributed)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
