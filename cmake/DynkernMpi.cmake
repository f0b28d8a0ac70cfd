# DYNKERN_MPI: distributed runs under mpirun/srun with MPI, ScaLAPACK and
# parallel HDF5 (docs/distributed.md). AUTO (the default) turns it on when all
# three are found (Debian: libopenmpi-dev, libscalapack-openmpi-dev,
# libhdf5-openmpi-dev); ON requires them; OFF builds without them (the
# single-process library, CLI and test suite are the same either way).
#
# Sets DYNKERN_WITH_MPI (ON/OFF) and, when ON, the INTERFACE target
# dynkern_mpi_deps (include directories and compile definitions, for the
# library's own sources only: no MPI, HDF5 or ScaLAPACK header reaches
# include/dynkern) and DYNKERN_MPI_LIBRARIES (absolute paths, so that a static
# dynkern carries them in its exported link interface without
# find_dependency() calls). src/distributed/CMakeLists.txt uses both.
set(DYNKERN_MPI AUTO CACHE STRING "Distributed runs with MPI, ScaLAPACK and parallel HDF5: AUTO, ON or OFF")
set_property(CACHE DYNKERN_MPI PROPERTY STRINGS AUTO ON OFF)
set(DYNKERN_WITH_MPI OFF)
if(NOT DYNKERN_MPI STREQUAL "OFF")
  find_package(MPI COMPONENTS C)
  set(HDF5_PREFER_PARALLEL TRUE)
  find_package(HDF5 COMPONENTS C)
  find_library(DYNKERN_SCALAPACK_LIBRARY NAMES scalapack-openmpi scalapack
               DOC "ScaLAPACK (with BLACS) built for the MPI found")
  set(_why "")
  if(NOT MPI_C_FOUND)
    string(APPEND _why " MPI (libopenmpi-dev)")
  endif()
  if(NOT HDF5_FOUND OR NOT HDF5_IS_PARALLEL)
    string(APPEND _why " parallel HDF5 (libhdf5-openmpi-dev)")
  endif()
  if(NOT DYNKERN_SCALAPACK_LIBRARY)
    string(APPEND _why " ScaLAPACK (libscalapack-openmpi-dev)")
  endif()
  if(_why STREQUAL "")
    set(DYNKERN_WITH_MPI ON)
  elseif(DYNKERN_MPI STREQUAL "ON")
    message(FATAL_ERROR "DYNKERN_MPI=ON, but not found:${_why}")
  else()
    message(STATUS "DYNKERN_MPI=AUTO: distributed runs off (not found:${_why})")
  endif()
endif()
if(DYNKERN_WITH_MPI)
  message(STATUS "DYNKERN_MPI: distributed runs on (MPI ${MPI_C_VERSION}, HDF5 ${HDF5_VERSION}, ${DYNKERN_SCALAPACK_LIBRARY})")
  add_library(dynkern_mpi_deps INTERFACE)
  target_include_directories(dynkern_mpi_deps INTERFACE ${MPI_C_INCLUDE_DIRS} ${HDF5_C_INCLUDE_DIRS})
  # The C API only: no MPI C++ bindings (deprecated, and noisy under -Wextra).
  target_compile_definitions(dynkern_mpi_deps INTERFACE ${HDF5_C_DEFINITIONS} OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  set(DYNKERN_MPI_LIBRARIES ${DYNKERN_SCALAPACK_LIBRARY} ${HDF5_C_LIBRARIES} ${MPI_C_LIBRARIES})
endif()
