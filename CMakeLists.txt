cmake_minimum_required(VERSION 3.22)
# C is enabled because PCL's VTK configuration on Debian 12 needs MPI's C target (see cmake/Dependencies.cmake).
project(tactex VERSION 0.1.0 LANGUAGES C CXX)

option(TACTEX_BUILD_TESTS "Build the gtest suite" ON)
option(TACTEX_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(TACTEX_WARNINGS_AS_ERRORS "Treat compiler warnings as errors on tactex's own targets" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)
include(TactexTargets)

# Layers, bottom up; each folder is one library and uses only the layers listed before it.
add_subdirectory(models)
add_subdirectory(solvers)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(planning)
add_subdirectory(experiments)
add_subdirectory(apps)

if(TACTEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TACTEX_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
