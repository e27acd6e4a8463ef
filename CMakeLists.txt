cmake_minimum_required(VERSION 3.25)
project(dpiflow VERSION 0.1.0 LANGUAGES CXX)

# ---- options ---------------------------------------------------------------
option(DPIFLOW_WERROR "Treat compiler warnings as errors" OFF)
option(DPIFLOW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DPIFLOW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DPIFLOW_BUILD_BENCH "Build the benchmarks in bench/" ON)
# Code for this machine's instruction set (-march=native: AVX2/AVX-512 and fused multiply-add); what it gains is
# measured in docs/results/dem-throughput.md. The binary may not run on an older CPU (a Slurm cluster's compute nodes), and
# its results differ from a portable build's in the last bits (fused multiply-add), which a chaotic impact turns
# into other trajectories; the build's version string ends in ".native" and every attempt records it.
option(DPIFLOW_NATIVE "Compile for this machine's CPU (-march=native)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# ---- dependencies: Debian 12 packages only (see .ci/install-deps) ----------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Ceres REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

# ---- common compile settings ------------------------------------------------
add_library(dpiflow_warnings INTERFACE)
target_compile_options(dpiflow_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(DPIFLOW_WERROR)
  target_compile_options(dpiflow_warnings INTERFACE -Werror)
endif()
if(DPIFLOW_NATIVE)
  add_compile_options(-march=native)
else()
  # No fused multiply-add in the portable build: its SSE2 code has none, and the AVX-512 lanes' functions,
  # whose target implies FMA, must give the scalar loops' bits (stages/dem/lane_ops8.hpp), so GCC may not
  # contract a * b + c there either.
  add_compile_options(-ffp-contract=off)
endif()
if(DPIFLOW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# The version a result was computed with: the build's git description.
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE DPIFLOW_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT DPIFLOW_GIT_DESCRIBE)
  set(DPIFLOW_GIT_DESCRIBE "unknown")
endif()
set(DPIFLOW_VERSION_STRING "${PROJECT_VERSION}+${DPIFLOW_GIT_DESCRIBE}")
if(DPIFLOW_NATIVE)
  string(APPEND DPIFLOW_VERSION_STRING ".native")
endif()

include_directories(${CMAKE_SOURCE_DIR})

# Dependencies point one way: engine/core <- store <- engine <- cli; stages -> engine/core only.
add_subdirectory(engine)
add_subdirectory(store)
add_subdirectory(stages)
add_subdirectory(engine/cli)

if(DPIFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(DPIFLOW_BUILD_BENCH)
  add_subdirectory(bench)
endif()
