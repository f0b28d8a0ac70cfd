include(GoogleTest)

# dynkern_test(<name> <sources>...): one GoogleTest binary, registered with
# ctest test by test. Tests see the private src/ headers too (white-box checks).
function(dynkern_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE dynkern::dynkern GTest::gtest GTest::gtest_main
                        dynkern_warnings dynkern_arch dynkern_sanitize)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES ENVIRONMENT "DYNKERN_CLI=$<$<TARGET_EXISTS:dynkern_cli>:$<TARGET_FILE:dynkern_cli>>"
               ENVIRONMENT_MODIFICATION "OMP_WAIT_POLICY=set:PASSIVE")
endfunction()

# One directory per library area (tests/<area>/ mirrors src/<area>/).
foreach(area core io kernels tiles solvers selection robot model cli experiment package)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
