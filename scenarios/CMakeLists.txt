# Build identification recorded in every results summary: regenerated at every build from
# `git describe` (cmake/WriteVersion.cmake), rewritten only when it changes.
set(VGDR_VERSION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/scenarios/report/version.h)
add_custom_target(vgdr_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/report/version.h.in
          -DOUT=${VGDR_VERSION_HEADER} -DPROJECT_VERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/WriteVersion.cmake
  BYPRODUCTS ${VGDR_VERSION_HEADER}
  COMMENT "vgdr: build identification from git describe"
  VERBATIM)
vgdr_module(vgdr_scenarios DEPS vgdr_coupling vgdr_dsp vgdr_rig vgdr_particles toml11::toml11 nlohmann_json::nlohmann_json
             CLI11::CLI11 utf8::cpp PRIVATE_DEPS PkgConfig::NLOPT_CXX)
target_include_directories(vgdr_scenarios PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(vgdr_scenarios vgdr_version)
# The run farm over MPI (studies/farm/mpi_farm.cpp) where CMake found MPI (cmake/Dependencies.cmake).
if(MPI_CXX_FOUND)
  target_link_libraries(vgdr_scenarios PUBLIC MPI::MPI_CXX)
  # Only MPI's C interface is used; its deprecated C++ bindings header warns under g++ 12.
  target_compile_definitions(vgdr_scenarios PUBLIC VGDR_HAVE_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
else()
  message(STATUS "vgdr: MPI not found; the run farm works on one machine only")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/studies/farm/mpi_farm.cpp PROPERTIES HEADER_FILE_ONLY ON)
endif()
target_compile_definitions(vgdr_scenarios PUBLIC VGDR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(vgdr cli/main.cpp)
target_link_libraries(vgdr PRIVATE vgdr_scenarios CLI11::CLI11 vgdr_warnings)
# Put the executable at build/vgdr so the README commands stay short.
set_target_properties(vgdr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_dependencies(vgdr vgdr_version)

if(VGDR_PYTHON)
  add_subdirectory(python)
endif()
