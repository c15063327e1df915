cmake_minimum_required(VERSION 3.22)
project(labelmesh VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LABELMESH_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LABELMESH_BUILD_BENCH "Build the benchmarks" ON)

find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(meshing)
add_subdirectory(tetra)
add_subdirectory(io)
add_subdirectory(pipelines)

if(LABELMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LABELMESH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
