# One GoogleTest executable per module: tests/<module>/*.cpp -> vgdr_<module>_tests.
include(GoogleTest)
foreach(module dsp rig particles coupling scenarios)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(srcs)
    add_executable(vgdr_${module}_tests ${srcs})
    target_link_libraries(vgdr_${module}_tests PRIVATE vgdr_${module} GTest::gtest_main GTest::gmock vgdr_warnings)
    target_compile_definitions(vgdr_${module}_tests PRIVATE
      VGDR_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
      VGDR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      VGDR_BINARY="$<TARGET_FILE:vgdr>")
    if(module STREQUAL "scenarios")
      set(label cli)  # end-to-end tests of the vgdr command
      add_dependencies(vgdr_${module}_tests vgdr)
    else()
      set(label unit)
    endif()
    gtest_discover_tests(vgdr_${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS ${label})
  endif()
endforeach()
