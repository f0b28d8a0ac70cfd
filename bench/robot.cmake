# Robot simulator: RNEA per call (with KDL's ChainIdSolver_RNE side by side,
# a reference only — never linked into the library) and data-set generation.
find_package(orocos_kdl REQUIRED)
dynkern_bench(bench_robot ${CMAKE_CURRENT_LIST_DIR}/bench_robot.cpp)
target_compile_definitions(bench_robot PRIVATE DYNKERN_TEST_WITH_KDL)
target_include_directories(bench_robot PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_include_directories(bench_robot SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(bench_robot PRIVATE ${orocos_kdl_LIBRARIES})
