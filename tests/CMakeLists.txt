# GoogleTest executables mirroring the source tree: tests/<module>/**/<subject>_test.cpp tests
# <module>/**/<subject>.{h,cpp}. Per module two executables:
#   vgdr_<module>_tests       every *_test.cpp except the slow ones; label `unit` (library tests) or
#                             `cli` (scenarios/: end-to-end runs of the vgdr command)
#   vgdr_<module>_slow_tests  every *_slow_test.cpp (a test that takes more than ~30 s on one core:
#                             short versions of the long validations); label `slow`
#   vgdr_scenarios_unit_tests every tests/scenarios/**/*_unit_test.cpp: pure functions of scenarios/
#                             (no run of the vgdr command); label `unit`
# `ctest -L unit` is the quick check; `ctest -LE slow` everything but the slow ones.
include(GoogleTest)

function(vgdr_test_executable target label module)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE vgdr_${module} GTest::gtest_main GTest::gmock vgdr_warnings)
  target_compile_definitions(${target} PRIVATE
    VGDR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    VGDR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    VGDR_BINARY="$<TARGET_FILE:vgdr>")
  if(module STREQUAL "scenarios")
    add_dependencies(${target} vgdr)
    if(MPI_CXX_FOUND)  # the run farm's tests over real MPI ranks
      target_compile_definitions(${target} PRIVATE VGDR_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    endif()
  endif()
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${label})
endfunction()

foreach(module dsp rig particles coupling scenarios)
  file(GLOB_RECURSE all_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  set(slow_srcs ${all_srcs})
  list(FILTER slow_srcs INCLUDE REGEX "_slow_test\\.cpp$")
  set(fast_srcs ${all_srcs})
  list(FILTER fast_srcs EXCLUDE REGEX "_slow_test\\.cpp$")
  if(module STREQUAL "scenarios")
    set(label cli)
    set(unit_srcs ${fast_srcs})
    list(FILTER unit_srcs INCLUDE REGEX "_unit_test\\.cpp$")
    list(FILTER fast_srcs EXCLUDE REGEX "_unit_test\\.cpp$")
    if(unit_srcs)
      vgdr_test_executable(vgdr_${module}_unit_tests unit ${module} ${unit_srcs})
    endif()
  else()
    set(label unit)
  endif()
  if(fast_srcs)
    vgdr_test_executable(vgdr_${module}_tests ${label} ${module} ${fast_srcs})
  endif()
  if(slow_srcs)
    vgdr_test_executable(vgdr_${module}_slow_tests slow ${module} ${slow_srcs})
  endif()
endforeach()

# The one-node Slurm cluster on localhost (tests/cluster/, docs/cluster.md): sbatch of a 2-task job that
# runs an MPI program with mpirun and with srun --mpi=pmix, and `vgdr sweep` of the tiny scenario. The
# scripts start and stop the cluster themselves (stop also after a failure) and end well inside the
# timeout; the test is skipped (exit 77) where Slurm or Open MPI is not installed or the user is not root.
add_test(NAME slurm_localhost_sbatch
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cluster/run_slurm_smoke.sh $<TARGET_FILE:vgdr>)
set_tests_properties(slurm_localhost_sbatch PROPERTIES LABELS cli TIMEOUT 300 SKIP_RETURN_CODE 77)

# The Python module's tests (pytest, tests/python/test_*.py, the examples among them), one ctest per
# file, with this build's module on PYTHONPATH; label cli. pytest exits with 5 when it collects no
# test: ctest reports that as skipped, neither passed nor failed.
if(VGDR_PYTHON AND VGDR_PYTEST)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(file ${python_tests})
    get_filename_component(name ${file} NAME_WE)
    add_test(NAME python.${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${file}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python.${name} PROPERTIES LABELS cli TIMEOUT 600 SKIP_RETURN_CODE 5
                         ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
