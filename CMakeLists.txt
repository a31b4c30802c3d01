# TERP: one catkin package `terp`. Also builds as a plain CMake project (no ROS: the cores, their
# gtests, the benchmarks and the Python module), so the algorithms never need a ROS master.
cmake_minimum_required(VERSION 3.16)
project(terp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)  # ROS 1 message headers do not compile as C++20
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TERP_WITH_ROS "Build as a catkin package with the ROS adapters" ON)
option(TERP_BUILD_TESTS "Build the gtests" ON)
option(TERP_BUILD_BENCHMARKS "Build the benchmark harnesses" ON)
option(TERP_BUILD_PYTHON "Build the pybind11 module of terp_training" ON)
option(TERP_WITH_TORCH "Load TorchScript models with libtorch" ON)

if(TERP_WITH_ROS)
  find_package(catkin QUIET COMPONENTS roscpp)
  if(NOT catkin_FOUND)
    message(STATUS "terp: catkin not found, building without ROS")
  endif()
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(PCL 1.10 REQUIRED COMPONENTS common filters)
find_package(octomap REQUIRED)
include(cmake/TerpTorch.cmake)
if(TERP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

if(catkin_FOUND)
  catkin_package(
    INCLUDE_DIRS terp_costmap_layer/core/include
    LIBRARIES terp_costmap_core
    CATKIN_DEPENDS roscpp
    DEPENDS EIGEN3 PCL OCTOMAP)
else()
  enable_testing()
endif()

add_subdirectory(terp_costmap_layer)
add_subdirectory(terp_local_planner)
if(TERP_BUILD_PYTHON)
  add_subdirectory(terp_training)
endif()
