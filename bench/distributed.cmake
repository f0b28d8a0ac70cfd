# Distributed runs (docs/distributed.md): a plain MPI program run under
# mpirun -np P by bench/run_distributed_bench.sh (not Google Benchmark: its
# timings must bracket collective calls on every rank).
if(DYNKERN_WITH_MPI)
  add_executable(bench_distributed ${CMAKE_CURRENT_LIST_DIR}/bench_distributed.cpp)
  target_link_libraries(bench_distributed PRIVATE dynkern::dynkern dynkern_mpi_deps dynkern_warnings dynkern_arch)
  target_include_directories(bench_distributed PRIVATE ${PROJECT_SOURCE_DIR}/bench ${PROJECT_SOURCE_DIR}/src)
endif()
