# Finds the Debian-packaged dependencies (see .ci/install-deps for the package names).
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6.4 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(toml11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(utf8cpp REQUIRED)  # libutfcpp-dev: the UTF-8 check before TOML parsing
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Open MPI (optional): the study commands' run farm over MPI ranks; without it they run on one machine
# and refuse to start under mpirun.
find_package(MPI COMPONENTS CXX)

# FFTW ships pkg-config files only.
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)

# NLopt (libnlopt-cxx-dev): the derivative-free optimiser of `vgdr calibrate --fit mu_pp`. Debian
# ships two CMake configs both named NLopt (nlopt and nlopt_cxx); pkg-config names the C++ one.
pkg_check_modules(NLOPT_CXX REQUIRED IMPORTED_TARGET nlopt_cxx)

# Bullet: Debian's BulletConfig.cmake is broken and CMake's FindBullet is single precision only.
# Use the double-precision collision libraries and define BT_USE_DOUBLE_PRECISION (mixing
# precisions links but crashes at run time).
find_path(BULLET_INCLUDE_DIR btBulletCollisionCommon.h PATH_SUFFIXES bullet REQUIRED)
find_library(BULLET_COLLISION_F64 BulletCollision-float64 REQUIRED)
find_library(BULLET_LINEARMATH_F64 LinearMath-float64 REQUIRED)
add_library(vgdr_bullet INTERFACE)
target_include_directories(vgdr_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIR})
target_link_libraries(vgdr_bullet INTERFACE ${BULLET_COLLISION_F64} ${BULLET_LINEARMATH_F64})
target_compile_definitions(vgdr_bullet INTERFACE BT_USE_DOUBLE_PRECISION)

if(VGDR_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(VGDR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

find_program(GNUPLOT_EXECUTABLE gnuplot)
if(NOT GNUPLOT_EXECUTABLE)
  message(WARNING "gnuplot not found: vgdr writes plot data and scripts but cannot render PNGs")
endif()
