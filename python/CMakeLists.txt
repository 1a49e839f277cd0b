# python: the safehands module for Debian's /usr/bin/python3 (the interpreter with Debian's numpy,
# torch and pytest; the python3 first on PATH may be another one). It is built as the package
# build/python/safehands (safehands/__init__.py and the _core extension); tools/setup.sh puts
# that folder on the interpreter's path.
set(Python3_EXECUTABLE /usr/bin/python3)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "pybind11 (Debian's pybind11-dev) was not found: tools/setup.sh installs it, or configure "
                      "with -DSAFEHANDS_BUILD_PYTHON=OFF")
endif()
set(SAFEHANDS_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "the folder holding the safehands package")
pybind11_add_module(_core NO_EXTRAS bindings.cpp)
target_link_libraries(_core PRIVATE safehands_cli)
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SAFEHANDS_PYTHON_DIR}/safehands)
configure_file(safehands/__init__.py ${SAFEHANDS_PYTHON_DIR}/safehands/__init__.py COPYONLY)
