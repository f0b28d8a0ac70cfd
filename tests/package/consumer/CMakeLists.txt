# A project outside dynkern's tree that uses the installed package
# (tests/package: built and run against a temporary install prefix): the
# aggregate dynkern::dynkern, and the core layer dynkern::core alone (which
# fails to link if core needed a symbol of a higher layer).
cmake_minimum_required(VERSION 3.20)
project(dynkern_consumer LANGUAGES CXX)
find_package(dynkern 0.1 REQUIRED)
add_executable(dynkern_consumer main.cpp)
# Compiled without -march=native: the library's public EIGEN_MAX_ALIGN_BYTES
# keeps Eigen objects interchangeable across the boundary.
target_link_libraries(dynkern_consumer PRIVATE dynkern::dynkern)
add_executable(dynkern_core_consumer core_only.cpp)
target_link_libraries(dynkern_core_consumer PRIVATE dynkern::core)
