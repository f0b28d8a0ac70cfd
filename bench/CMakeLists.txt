# dynkern_bench(<name> <sources>...): a Google Benchmark program bench/<name>.
function(dynkern_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE dynkern::dynkern benchmark::benchmark dynkern_warnings dynkern_arch)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/bench ${PROJECT_SOURCE_DIR}/src)
endfunction()

# Each area's benchmark is listed in bench/<area>.cmake (bench_<area>.cpp beside it).
file(GLOB _bench_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(list ${_bench_lists})
  include(${list})
endforeach()
