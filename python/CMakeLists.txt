# The Python package `dynkern` (docs/python.md): the compiled core
# `dynkern._dynkern` (pybind11, python/src/) and the pure-Python layer
# (python/dynkern/), assembled in ${CMAKE_BINARY_DIR}/python/dynkern so that
# `PYTHONPATH=build/python /usr/bin/python3 -c "import dynkern"` works from the
# build tree; `cmake --install` puts the package into the interpreter's
# site-packages (DYNKERN_PYTHON_INSTALL_DIR).
if(DYNKERN_SANITIZE)
  message(FATAL_ERROR "DYNKERN_PYTHON and DYNKERN_SANITIZE: the interpreter cannot load a sanitized module; turn one off")
endif()
if(NOT (Python3_FOUND AND pybind11_FOUND))
  message(FATAL_ERROR "DYNKERN_PYTHON needs pybind11 (pybind11-dev) and the Python 3 headers (python3-dev) for "
                      "${Python3_EXECUTABLE}; scripts/install-deps.sh installs them (or configure with -DDYNKERN_PYTHON=OFF)")
endif()

set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/dynkern)
pybind11_add_module(dynkern_python MODULE NO_EXTRAS
  src/module.cpp src/bind_model.cpp src/bind_fit.cpp src/bind_robot.cpp src/bind_kernels.cpp src/bind_testing.cpp
  src/errors.cpp src/numpy_views.cpp src/views.cpp src/fit_adapter.cpp src/model_bytes.cpp)
set_target_properties(dynkern_python PROPERTIES OUTPUT_NAME _dynkern LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(dynkern_python PRIVATE dynkern::dynkern dynkern_warnings dynkern_arch dynkern_sanitize)

# The pure-Python files, copied next to the extension (configure_file makes
# CMake re-copy a file when it changes).
set(python_files __init__.py __init__.pyi _estimator.py _simulate.py _threads.py py.typed)
foreach(f ${python_files})
  configure_file(dynkern/${f} ${package_dir}/${f} COPYONLY)
endforeach()

# Install into the interpreter's site-packages (sysconfig's platlib). Under
# the install prefix it is given relative to it, so `cmake --install build
# --prefix DIR` puts the package in DIR/lib/python3.X/... and the default
# prefix /usr/local gives /usr/local/lib/python3.X/dist-packages on Debian.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
                OUTPUT_VARIABLE platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
cmake_path(IS_PREFIX CMAKE_INSTALL_PREFIX "${platlib}" NORMALIZE under_prefix)
if(under_prefix)
  cmake_path(RELATIVE_PATH platlib BASE_DIRECTORY ${CMAKE_INSTALL_PREFIX} OUTPUT_VARIABLE platlib)
endif()
set(DYNKERN_PYTHON_INSTALL_DIR "${platlib}" CACHE PATH
    "Where `cmake --install` puts the package dynkern (relative: under the install prefix)")
install(TARGETS dynkern_python LIBRARY DESTINATION ${DYNKERN_PYTHON_INSTALL_DIR}/dynkern COMPONENT python)
list(TRANSFORM python_files PREPEND ${package_dir}/ OUTPUT_VARIABLE installed_files)
install(FILES ${installed_files} DESTINATION ${DYNKERN_PYTHON_INSTALL_DIR}/dynkern COMPONENT python)

# The pytest suite (python/tests/) as one ctest entry, on the build tree's package.
if(DYNKERN_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 300 LABELS python
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};DYNKERN_CLI=$<$<TARGET_EXISTS:dynkern_cli>:$<TARGET_FILE:dynkern_cli>>;DYNKERN_BUILD_DIR=${PROJECT_BINARY_DIR}"
    ENVIRONMENT_MODIFICATION "OMP_WAIT_POLICY=set:PASSIVE")
endif()
