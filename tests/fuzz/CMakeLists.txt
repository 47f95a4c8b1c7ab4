# libFuzzer targets (configure with CXX=clang++ -DVGDR_FUZZ=ON; tests/fuzz/run.sh does it): one per
# reader that takes a file from outside, each linking only the module it reads for.
foreach(pair recording:vgdr_dsp stl:vgdr_particles scenario:vgdr_scenarios)
  string(REPLACE ":" ";" pair ${pair})
  list(GET pair 0 target)
  list(GET pair 1 module)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE ${module})
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
