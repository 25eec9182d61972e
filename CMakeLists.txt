cmake_minimum_required(VERSION 3.25)
project(brickyard VERSION 0.1.0 LANGUAGES CXX)

# CUDA is opt-in at configure time but on by default wherever nvcc exists: every build here compiles the
# kernels. BRICKYARD_CUDA=OFF gives a CPU-only build (the CPU reference raycaster still works).
include(CheckLanguage)
check_language(CUDA)
if(CMAKE_CUDA_COMPILER)
  set(_by_cuda_default ON)
else()
  set(_by_cuda_default OFF)
endif()
option(BRICKYARD_CUDA "Build the CUDA raycaster (needs nvcc)" ${_by_cuda_default})
option(BRICKYARD_BENCH "Build brickyard_bench (needs Google Benchmark)" ON)
option(BRICKYARD_TESTS "Build the GoogleTest suites" ON)
option(BRICKYARD_TF_PAIRS "Job kernels read the transfer function as (entry, difference) pairs (an experiment; README Speed)" OFF)
option(BRICKYARD_FMA "Raycaster fuses a sample's multiply-adds, in the kernels and the CPU reference alike (an experiment; README Speed)" OFF)
option(BRICKYARD_SYNC_LANE_EXIT "Synchronised ray orders: after the warp's lag each lane marches on and leaves on its own, no vote per step (about 2% faster on an H200, same pixels; README Speed)" ON)
option(BRICKYARD_FORCE_OCCUPANCY "Job kernels limited to 32 registers, so that an SM holds 2048 threads (an experiment; README Speed)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(BRICKYARD_CUDA)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    set(CMAKE_CUDA_ARCHITECTURES 90)
  endif()
  enable_language(CUDA)
  # CMake 3.25 (Debian 12) does not know nvcc's C++20 dialect flag; tell it (newer CMake knows it already).
  if(NOT CMAKE_CUDA20_STANDARD_COMPILE_OPTION)
    set(CMAKE_CUDA20_STANDARD_COMPILE_OPTION "-std=c++20")
    set(CMAKE_CUDA20_EXTENSION_COMPILE_OPTION "-std=c++20")
  endif()
  set(CMAKE_CUDA_STANDARD 20)
  set(CMAKE_CUDA_STANDARD_REQUIRED ON)
  find_package(CUDAToolkit REQUIRED)
endif()

find_package(Boost REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)
find_package(MPI COMPONENTS CXX)
find_package(Threads REQUIRED)

# One place for warnings (Taskflow habit): every target links it, nothing sets directory-wide flags.
add_library(brickyard_warnings INTERFACE)
target_compile_options(brickyard_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)

add_subdirectory(core)
add_subdirectory(gpu)
add_subdirectory(sim)
add_subdirectory(experiments)

if(BRICKYARD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
