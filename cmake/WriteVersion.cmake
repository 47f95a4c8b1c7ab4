# Script mode (cmake -P): writes the build identification header from `git describe`.
# Run at every build by the vgdr_version target (scenarios/CMakeLists.txt), so an incrementally
# rebuilt build directory stamps the commit it was built from, not the one it was configured at.
# configure_file rewrites OUT only when the text changes, so an unchanged commit recompiles nothing.
# Inputs (-D): SOURCE_DIR (repository root), IN (version.h.in), OUT (generated header),
# PROJECT_VERSION (the CMake project version).
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE VGDR_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT VGDR_GIT_DESCRIBE)
  set(VGDR_GIT_DESCRIBE "unknown")
endif()
configure_file(${IN} ${OUT} @ONLY)
