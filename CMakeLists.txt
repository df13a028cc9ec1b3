cmake_minimum_required(VERSION 3.20)
project(tidesph VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Cluster nodes differ from the login node, so the default binary targets the generic ISA.
option(TIDESPH_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
option(TIDESPH_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(TIDESPH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TIDESPH_FUZZ "Build the libFuzzer targets over an instrumented library (Clang)" OFF)
option(TIDESPH_OPENMP "Threads inside a rank (OpenMP, OMP_NUM_THREADS)" ON)

find_package(MPI REQUIRED COMPONENTS C CXX)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "tidesph needs the parallel (MPI) build of HDF5; found a serial one at ${HDF5_INCLUDE_DIRS}")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GSL REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
if(TIDESPH_OPENMP)
  # GCC's own libgomp; a compiler without it (Clang without libomp-dev) builds one thread a rank.
  find_package(OpenMP COMPONENTS CXX)
endif()

add_library(tidesph_warnings INTERFACE)
target_compile_options(tidesph_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(TIDESPH_NATIVE)
  # One path only, the build machine's: no clones per instruction set (src/core/clones.hpp).
  target_compile_options(tidesph_warnings INTERFACE -march=native)
  target_compile_definitions(tidesph_warnings INTERFACE TIDESPH_NATIVE_ARCH)
endif()
if(TIDESPH_SANITIZE)
  # -O1 (after the build type's -O3 on the command line, so it wins): the level AddressSanitizer
  # is documented for, at about half the compile time of -O3.
  target_compile_options(tidesph_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -O1)
  target_link_options(tidesph_warnings INTERFACE -fsanitize=address,undefined)
endif()

if(TIDESPH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TIDESPH_FUZZ needs Clang with libFuzzer (CXX=clang++; Debian: clang-14, libfuzzer-14-dev)")
  endif()
  # -Wno-pass-failed: Clang cannot honour every `#pragma omp simd` that GCC vectorises; the
  # fuzz build is about input handling, not speed.
  target_compile_options(tidesph_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                    -fno-omit-frame-pointer -Wno-pass-failed)
  target_link_options(tidesph_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src)
add_subdirectory(bench)

if(TIDESPH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
elseif(TIDESPH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
