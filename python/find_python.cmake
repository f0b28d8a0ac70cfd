# Finds what the Python module needs. Included from the top-level
# CMakeLists.txt before option(DYNKERN_PYTHON), whose default is
# DYNKERN_PYTHON_FOUND. Prefers Debian's /usr/bin/python3 (it has numpy and
# scikit-learn) over an interpreter earlier on PATH such as pyenv's; choose
# another with -DPython3_EXECUTABLE=/path/to/python3.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the dynkern module is built for")
endif()
find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  # pybind11 sees Python3_FOUND and uses this interpreter (its FindPython mode).
  find_package(pybind11 2.6 QUIET CONFIG)
endif()
if(Python3_FOUND AND pybind11_FOUND)
  set(DYNKERN_PYTHON_FOUND ON)
else()
  set(DYNKERN_PYTHON_FOUND OFF)
endif()
