cmake_minimum_required(VERSION 3.20)
project(dynkern VERSION 0.1.0 DESCRIPTION "Structured-kernel inverse dynamics learning" LANGUAGES C CXX)

option(DYNKERN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DYNKERN_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(DYNKERN_BUILD_CLI "Build the dynkern command-line tool" ON)
option(DYNKERN_BUILD_EXAMPLES "Build the example programs (examples/, run by the tests)" ON)
option(DYNKERN_NATIVE "Compile the library for this machine's CPU (-march=native)" ON)
option(DYNKERN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DYNKERN_FUZZ "Build the libFuzzer targets (tests/fuzz/; Clang; implies DYNKERN_SANITIZE)" OFF)
if(DYNKERN_FUZZ)
  set(DYNKERN_SANITIZE ON)
endif()
# The Python module (python/, docs/python.md): on when pybind11 and the Python
# headers are found (off in sanitizer builds: Python cannot load an ASan module).
set(DYNKERN_PYTHON_FOUND OFF)
if(NOT DYNKERN_SANITIZE AND (NOT DEFINED DYNKERN_PYTHON OR DYNKERN_PYTHON))
  include(python/find_python.cmake)
endif()
option(DYNKERN_PYTHON "Build the Python module dynkern (python/; default: on when pybind11 and the Python headers are found)"
       ${DYNKERN_PYTHON_FOUND})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- dependencies (all from Debian's packages; scripts/install-deps.sh) ----
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
set(BLA_VENDOR OpenBLAS)
find_package(BLAS REQUIRED)
find_package(LAPACK REQUIRED)
find_package(CHOLMOD REQUIRED)
find_package(nanoflann REQUIRED CONFIG)  # header-only k-d tree (libnanoflann-dev), private
find_package(nlohmann_json 3 REQUIRED)
include(DynkernMpi)  # option DYNKERN_MPI: MPI, ScaLAPACK, parallel HDF5 (docs/distributed.md)

# ---- internal flag targets (never global CMAKE_CXX_FLAGS edits) ----
add_library(dynkern_warnings INTERFACE)
target_compile_options(dynkern_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>
  # GCC 12 false positives inside inlined AVX-512 intrinsics and std::string copies.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized -Wno-restrict>)

add_library(dynkern_arch INTERFACE)
if(DYNKERN_NATIVE)
  target_compile_options(dynkern_arch INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-march=native>)
endif()

# dynkern_sanitize instruments what links it (the library's layers, the CLI,
# the fuzz harnesses); dynkern_sanitize_runtime only links the sanitizer
# runtimes: the test programs use it, so that the library they call is
# checked while their own code (naive references, assertions) is compiled
# without instrumentation — about half of the sanitizer build's time
# (docs/performance.md, "CI time").
add_library(dynkern_sanitize INTERFACE)
add_library(dynkern_sanitize_runtime INTERFACE)
if(DYNKERN_SANITIZE)
  target_compile_options(dynkern_sanitize INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(dynkern_sanitize INTERFACE -fsanitize=address,undefined)
  target_link_options(dynkern_sanitize_runtime INTERFACE -fsanitize=address,undefined)
endif()
if(DYNKERN_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DYNKERN_FUZZ needs Clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()

# ---- the library: layered targets dynkern::numerics, ::robot, ::core, ::experiment and
# the aggregate dynkern::dynkern (src/CMakeLists.txt; docs/design.md, "Targets") ----
# <dynkern/version.hpp> is generated from the project version.
configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/dynkern/version.hpp @ONLY)
add_subdirectory(src)

if(DYNKERN_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  add_subdirectory(cli)
endif()

if(DYNKERN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(DYNKERN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(DYNKERN_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(DYNKERN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(DYNKERN_PYTHON)
  add_subdirectory(python)
endif()

# ---- install and export: find_package(dynkern) from an install prefix ----
# (the targets are installed where they are made: cmake/DynkernLayer.cmake, src/CMakeLists.txt)
install(DIRECTORY include/dynkern DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/dynkern/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dynkern)
install(EXPORT dynkernTargets NAMESPACE dynkern:: FILE dynkernTargets.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dynkern)
configure_package_config_file(cmake/dynkernConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/dynkernConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dynkern)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dynkernConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dynkernConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/dynkernConfigVersion.cmake
              cmake/FindCHOLMOD.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dynkern)
