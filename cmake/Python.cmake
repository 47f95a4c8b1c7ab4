# The Python module (scenarios/python/): Python 3 with numpy and pybind11, found here so that the
# libraries are compiled position-independent (they are linked into the module) before any target
# exists. Without them VGDR_PYTHON turns off with a message and the rest builds as before.
# The interpreter: Python_EXECUTABLE when given (pip install . passes its own), else the first of
# `python3` on PATH and Debian's /usr/bin/python3 that imports numpy (a pyenv shim without numpy is
# skipped).
if(NOT VGDR_PYTHON)
  return()
endif()
if(NOT DEFINED Python_EXECUTABLE)
  foreach(candidate python3 /usr/bin/python3)
    find_program(vgdr_python_candidate NAMES ${candidate} NO_CACHE)
    if(vgdr_python_candidate)
      execute_process(COMMAND ${vgdr_python_candidate} -c "import numpy" RESULT_VARIABLE vgdr_numpy_rc
                      OUTPUT_QUIET ERROR_QUIET)
      if(vgdr_numpy_rc EQUAL 0)
        set(Python_EXECUTABLE ${vgdr_python_candidate})
        break()
      endif()
    endif()
    unset(vgdr_python_candidate)
  endforeach()
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module NumPy)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  if(VGDR_PYTHON_REQUIRED)  # pip install . (setup.py): the module is what it builds
    message(FATAL_ERROR "vgdr: Python 3 with numpy and pybind11 are needed for the Python module "
                        "(Debian: python3-dev python3-numpy pybind11-dev)")
  endif()
  message(STATUS "vgdr: Python 3 with numpy, or pybind11, not found: the Python module is not built "
                 "(Debian: python3-dev python3-numpy pybind11-dev)")
  set(VGDR_PYTHON OFF)
  return()
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# The libraries are position-independent for the module, and so for the vgdr executable too. -fPIC alone
# lets the compiler assume that any exported function may be interposed at load time, so it does not
# inline or specialise calls between them; nothing interposes vgdr's functions, and without that
# assumption the DEM step costs what it does without -fPIC (BM_Drum/3600/1/3: 71-72 ms per 200 steps
# without -fPIC, 74.5-75 with it, 71.3-73 with this flag; docs/performance.md).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-fno-semantic-interposition)
endif()
# pytest for the Python tests (tests/python/), with the module's interpreter.
execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest" RESULT_VARIABLE vgdr_pytest_rc OUTPUT_QUIET ERROR_QUIET)
if(vgdr_pytest_rc EQUAL 0)
  set(VGDR_PYTEST ON)
else()
  set(VGDR_PYTEST OFF)
  message(STATUS "vgdr: pytest not found for ${Python_EXECUTABLE}: the Python tests are not registered (python3-pytest)")
endif()
