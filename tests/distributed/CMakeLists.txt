# Distributed tests (docs/distributed.md): each program runs under
# mpiexec -n 1, 2 and 3 (oversubscribed on small machines), one OpenMP thread
# per rank. OpenMPI refuses to run as root unless told: the variables are set
# here, for the tests only.
if(NOT DYNKERN_WITH_MPI)
  return()
endif()

set(_mpi_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")

# dynkern_mpi_test(<name> <sources>...): a test program with the MPI main,
# registered as <name>.np1, .np2 and .np3. The area sits in dynkern::numerics,
# but the model tests fit models: every program links dynkern::core.
function(dynkern_mpi_test name)
  add_executable(${name} ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/mpi_main.cpp)
  target_link_libraries(${name} PRIVATE dynkern::core GTest::gtest dynkern_warnings dynkern_arch dynkern_sanitize_runtime)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>
                         $<$<CXX_COMPILER_ID:GNU>:-Wno-uninitialized>)
  foreach(np 1 2 3)
    add_test(NAME Distributed.${name}.np${np}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe $<TARGET_FILE:${name}>)
    set_tests_properties(Distributed.${name}.np${np} PROPERTIES ENVIRONMENT "${_mpi_env}" TIMEOUT 180
                         LABELS "distributed" PROCESSORS ${np})
  endforeach()
endfunction()

dynkern_mpi_test(test_distributed_communicator test_communicator.cpp)
dynkern_mpi_test(test_distributed_data test_data.cpp)
dynkern_mpi_test(test_distributed_solvers test_solvers.cpp)
dynkern_mpi_test(test_distributed_model test_model.cpp)

# The command line under mpiexec: one ordinary test program that starts
# `mpiexec -n P dynkern ...` itself.
if(TARGET dynkern_cli)
  add_executable(test_distributed_cli test_cli_distributed.cpp)
  target_link_libraries(test_distributed_cli PRIVATE dynkern::dynkern GTest::gtest GTest::gtest_main dynkern_warnings
                        dynkern_arch dynkern_sanitize_runtime)
  target_include_directories(test_distributed_cli PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(test_distributed_cli PRIVATE DYNKERN_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_distributed_cli dynkern_cli)
  # One ctest test for the program (gtest_discover_tests would split the
  # ENVIRONMENT list).
  add_test(NAME Distributed.test_distributed_cli COMMAND test_distributed_cli)
  set_tests_properties(Distributed.test_distributed_cli PROPERTIES
                       ENVIRONMENT "DYNKERN_CLI=$<TARGET_FILE:dynkern_cli>;${_mpi_env}" LABELS "distributed" TIMEOUT 240)
endif()
