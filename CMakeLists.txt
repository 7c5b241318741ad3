cmake_minimum_required(VERSION 3.25)
project(doe VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Measurable dynamic-object elimination for RGB-D SLAM")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Everything runnable lands in build/bin.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(DOE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DOE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(DOE_WERROR "Treat warnings in doe's own code as errors" ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(DoeTargets)
include(DoeDependencies)
include(DoeFuzzing)

# Layer order (see README, "Architecture"): core <- sim, filter <- slam <- tools.
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(filter)
add_subdirectory(slam)
add_subdirectory(tools)

include(DoeInstall)

if(DOE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DOE_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
