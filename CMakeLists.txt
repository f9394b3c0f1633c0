cmake_minimum_required(VERSION 3.20)
project(lsc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
option(LSC_NATIVE "Optimise for the build machine (-march=native)" ON)
option(LSC_WITH_VTK "Build the VTK export and rendering tools" ON)
option(LSC_WITH_CGAL "Build the CGAL Laguerre-Voronoi packing measure" ON)
option(LSC_FUZZ "Build only the library and the libFuzzer targets (clang; fuzz/run.sh)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)

add_compile_options(-Wall -Wextra -Wpedantic)
# Eigen's own SSE code for 3-vectors (a packet of two and a scalar) keeps
# GCC from vectorising the engine's pair loop over pairs; without it the
# loop runs 8 pairs per AVX-512 instruction. It changes Eigen's alignment,
# so it holds for every target alike.
add_compile_definitions(EIGEN_DONT_VECTORIZE)
if(LSC_NATIVE)
  add_compile_options(-march=native)
endif()

if(LSC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LSC_FUZZ needs clang (libFuzzer): CXX=clang++ CC=clang")
  endif()
  # -fno-sanitize-recover: a UBSan report is a crash the fuzzer keeps.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(libcommon)
  add_subdirectory(fuzz)
  return()
endif()

add_subdirectory(libcommon)
add_subdirectory(tools)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
