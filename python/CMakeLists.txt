# The Python module `bpe` (pybind11, numpy arrays through pybind11/eigen.h): scenario files, the
# in-process simulator and the building blocks of bpe::core. Built as build/<preset>/python/bpe*.so
# (PYTHONPATH=build/release/python); installed into BPE_PYTHON_INSTALL_DIR under the prefix.
# Debian's python3 (/usr/bin/python3), where python3-numpy and python3-pytest are, unless another
# is given with -DPython3_EXECUTABLE (another python3 on PATH, pyenv's say, may lack numpy).
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "Python module skipped: pybind11 or the Python headers not found (Debian's "
                 "pybind11-dev, python3-dev)")
  return()
endif()

# The module links the static libraries into a shared object: they need position-independent code.
set_target_properties(bpe_core bpe_scenario bpe_runtime bpe_report bpe_dashboard_page
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)

pybind11_add_module(bpe_python MODULE bpe_module.cpp)
set_target_properties(bpe_python PROPERTIES OUTPUT_NAME bpe
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(bpe_python PRIVATE bpe::runtime bpe::report bpe::scenario bpe::core
                      bpe::warnings)

# Debian's place for modules of the system's python3 (/usr/lib/python3/dist-packages); under
# another prefix, PYTHONPATH=PREFIX/lib/python3/dist-packages.
set(BPE_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages
    CACHE STRING "where cmake --install puts the Python module, relative to the prefix")
install(TARGETS bpe_python LIBRARY DESTINATION ${BPE_PYTHON_INSTALL_DIR} COMPONENT python)

if(BPE_BUILD_TESTS)
  # pytest under ctest: the module from this build, ./bpe sim's program for the comparison.
  find_program(BPE_PYTEST NAMES pytest-3 pytest)
  if(BPE_PYTEST)
    add_test(NAME python.module
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python.module PROPERTIES LABELS unit-python
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};BPE_SOURCE_DIR=${PROJECT_SOURCE_DIR};BPE_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  else()
    message(STATUS "Python tests skipped: pytest not found (Debian's python3-pytest)")
  endif()
endif()
