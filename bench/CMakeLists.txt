# Each bench/bench_*.cpp is one Google Benchmark executable linking every module.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE vgdr_scenarios benchmark::benchmark vgdr_warnings)
endforeach()
