# Each area lists its own sources (keeps parallel work from colliding here).
target_compile_definitions(dynkern PRIVATE EIGEN_DONT_PARALLELIZE)
foreach(area core io kernels tiles solvers selection robot model experiment distributed)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
