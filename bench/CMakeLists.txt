# Each bench/bench_*.cpp is one Google Benchmark executable linking every module.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE vgdr_scenarios benchmark::benchmark vgdr_warnings)
endforeach()

# The run farm's scheduler on many ranks, from measured run costs (docs/cluster.md, Scaling).
add_executable(farm_model farm_model.cpp)
target_link_libraries(farm_model PRIVATE vgdr_scenarios CLI11::CLI11 vgdr_warnings)
