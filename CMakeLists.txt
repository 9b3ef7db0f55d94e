cmake_minimum_required(VERSION 3.20)
project(microsculpt VERSION 0.1.0 LANGUAGES CXX)

option(MICROSCULPT_BUILD_TESTS "Build the gtest/pytest suites" ON)
option(MICROSCULPT_BUILD_PYTHON "Build the pybind11 module microsculpt._core" OFF)
option(MICROSCULPT_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang; scripts/fuzz.sh)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warnings for our own targets only; never fast-math (the tracer relies on inf/NaN checks).
add_library(microsculpt_warnings INTERFACE)
target_compile_options(microsculpt_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter)

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
# Debian's OpenImageIO CMake package lists the command-line tools as imported targets and
# fails without openimageio-tools (which pulls Qt); pkg-config has what we need.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(OpenEXR REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(embree 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(tracer)
add_subdirectory(cli)
if(MICROSCULPT_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
if(MICROSCULPT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(MICROSCULPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
