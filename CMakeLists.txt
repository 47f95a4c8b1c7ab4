# vgdr — the virtual gravitational displacement rheometer.
cmake_minimum_required(VERSION 3.25)
project(vgdr VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VGDR_WERROR "Treat compiler warnings as errors (CI)" OFF)
option(VGDR_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(VGDR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VGDR_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(VGDR_PYTHON "Build the Python module vgdr (pybind11, numpy); off by itself when they are missing" ON)
option(VGDR_FUZZ "Build the libFuzzer targets in tests/fuzz/ (clang; ASan + UBSan; tests/fuzz/run.sh)" OFF)

include(cmake/Dependencies.cmake)
include(cmake/Python.cmake)
include(cmake/VgdrModule.cmake)

# Warnings apply to our targets only (vgdr_warnings is linked privately by every module).
add_library(vgdr_warnings INTERFACE)
target_compile_options(vgdr_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${VGDR_WERROR}>:-Werror>)
# -Wno-pass-failed (clang): clang cannot vectorise the `omp simd` loops of an instrumented build and says
# so as a warning, which -Werror (the CI's sanitizer pass) would turn into an error.
set(vgdr_instrumented_no_vector_warning $<$<CXX_COMPILER_ID:Clang>:-Wno-pass-failed>)
if(VGDR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      ${vgdr_instrumented_no_vector_warning})
  add_link_options(-fsanitize=address,undefined)
endif()
if(VGDR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VGDR_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined ${vgdr_instrumented_no_vector_warning})
  add_link_options(-fsanitize=address,undefined)
endif()

# Module libraries; dependency direction: dsp, rig, particles <- coupling <- scenarios.
add_subdirectory(dsp)
add_subdirectory(rig)
add_subdirectory(particles)
add_subdirectory(coupling)
add_subdirectory(scenarios)

if(VGDR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VGDR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(VGDR_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
