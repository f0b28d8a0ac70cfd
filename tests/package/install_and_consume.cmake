# Runs `cmake --install` of BUILD_DIR into WORK_DIR/prefix, then configures,
# builds and runs the consumer project against that prefix alone.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "ok: ${ARGN}")
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

set(config_args)
if(CONFIG)
  set(config_args --config ${CONFIG})
endif()
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix" ${config_args})
if(NOT EXISTS "${WORK_DIR}/prefix/include/dynkern/dynkern.hpp")
  message(FATAL_ERROR "the umbrella header was not installed")
endif()
# Only the prefix is searched: the build tree is not on any path.
run(${CMAKE_COMMAND} -S "${CONSUMER_DIR}" -B "${WORK_DIR}/build"
    -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix
    -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build" ${config_args})
foreach(program dynkern_consumer dynkern_core_consumer)
  find_program(consumer_${program} NAMES ${program} PATHS "${WORK_DIR}/build" "${WORK_DIR}/build/${CONFIG}" NO_DEFAULT_PATH)
  if(NOT consumer_${program})
    message(FATAL_ERROR "${program} binary not found")
  endif()
  run("${consumer_${program}}")
  message(STATUS "${last_output}")
  if(NOT last_output MATCHES "consumer: ok")
    message(FATAL_ERROR "${program} did not report success")
  endif()
endforeach()
