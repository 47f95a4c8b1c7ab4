# The Python module: vgdr._vgdr (the bindings here) beside a copy of the pure-Python package vgdr/,
# both in <build>/python/vgdr, so that PYTHONPATH=<build>/python gives `import vgdr` (the tests and
# examples run so); `pip install .` (setup.py) builds the same targets and copies them into the wheel.
set(VGDR_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/vgdr CACHE INTERNAL "the importable package")
pybind11_add_module(_vgdr MODULE NO_EXTRAS
  module.cpp analysis_bindings.cpp scenario_bindings.cpp run_bindings.cpp)
target_link_libraries(_vgdr PRIVATE vgdr_scenarios vgdr_warnings)
# The vgdr executable the studies start as child runs when the package has none of its own (a build
# tree; an installed package carries vgdr/bin/vgdr).
target_compile_definitions(_vgdr PRIVATE VGDR_BUILD_EXECUTABLE="$<TARGET_FILE:vgdr>")
set_target_properties(_vgdr PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${VGDR_PYTHON_PACKAGE_DIR})
add_dependencies(_vgdr vgdr)
# The pure-Python files, copied at every build (a custom target is always out of date; the copy only
# writes files that changed).
file(GLOB vgdr_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vgdr/*.py)
add_custom_target(vgdr_python_package ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${VGDR_PYTHON_PACKAGE_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${vgdr_python_sources} ${VGDR_PYTHON_PACKAGE_DIR}
  VERBATIM)
add_dependencies(_vgdr vgdr_python_package)
