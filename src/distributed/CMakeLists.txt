# Distributed runs (docs/distributed.md). The communicator interface, the
# single-process communicator and partitions are in every build; MPI,
# parallel HDF5 and ScaLAPACK only with DYNKERN_MPI (cmake/DynkernMpi.cmake),
# privately: their headers never reach include/dynkern.
target_sources(dynkern_numerics PRIVATE communicator.cpp data.cpp metrics.cpp)
if(DYNKERN_WITH_MPI)
  target_sources(dynkern_numerics PRIVATE mpi_communicator.cpp data_mpi.cpp scalapack.cpp)
  target_link_libraries(dynkern_numerics PRIVATE $<BUILD_INTERFACE:dynkern_mpi_deps> ${DYNKERN_MPI_LIBRARIES})
else()
  target_sources(dynkern_numerics PRIVATE session_serial.cpp data_serial.cpp scalapack_serial.cpp)
endif()
