configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/scenarios/version.h @ONLY)
vgdr_module(vgdr_scenarios DEPS vgdr_coupling vgdr_dsp vgdr_rig vgdr_particles toml11::toml11 nlohmann_json::nlohmann_json)
target_include_directories(vgdr_scenarios PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(vgdr_scenarios PUBLIC VGDR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(vgdr main.cpp)
target_link_libraries(vgdr PRIVATE vgdr_scenarios CLI11::CLI11 vgdr_warnings)
# Put the executable at build/vgdr so the README commands stay short.
set_target_properties(vgdr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
