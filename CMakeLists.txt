cmake_minimum_required(VERSION 3.25)
project(edgescene VERSION 0.1.0 LANGUAGES CXX)

# 3D semantic scene perception with distributed smart edge sensors.
# One static library per layer (docs/architecture.md), one CLI binary, one test binary per layer.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(EDGESCENE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(EDGESCENE_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; scripts/fuzz uses build-fuzz/)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(absl REQUIRED)
find_package(Threads REQUIRED)
# OpenCV 4.6 (Debian libopencv-dev): the sensor's DNN backend and image warps; apps' and tests' image I/O.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc dnn imgcodecs videoio)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Every layer globs its own sources so that adding a file needs no CMake edit.
function(edgescene_layer name dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${dir}/*.cpp)
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/src)
endfunction()

add_subdirectory(src)
if(EDGESCENE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EDGESCENE_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
