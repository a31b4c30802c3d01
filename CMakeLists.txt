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

# The ROS packages the adapters and nodes use (all packaged by Debian 12).
set(TERP_ROS_COMPONENTS roscpp roslib tf2 tf2_ros tf2_eigen tf2_geometry_msgs std_msgs sensor_msgs
  nav_msgs geometry_msgs visualization_msgs diagnostic_updater dynamic_reconfigure)
if(TERP_WITH_ROS)
  find_package(catkin QUIET COMPONENTS ${TERP_ROS_COMPONENTS} message_generation)
  if(NOT catkin_FOUND)
    message(STATUS "terp: catkin not found, building without ROS")
  endif()
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(PCL 1.10 REQUIRED COMPONENTS common filters)
find_package(octomap REQUIRED)
include(cmake/TerpTorch.cmake)
include(cmake/TerpLinkCheck.cmake)
if(TERP_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()

if(catkin_FOUND)
  # terp/TerrainFrame: the cost-map core's frame as it travels from the cost-map node to the
  # planner node.
  add_message_files(DIRECTORY msg FILES TerrainFrame.msg)
  generate_messages(DEPENDENCIES std_msgs)
  # dynamic_reconfigure Config types from the cores' field declarations (cfg/terp_cfg.py).
  generate_dynamic_reconfigure_options(cfg/TerpCostmap.cfg cfg/TerpPlanner.cfg)
  foreach(_cfg TerpCostmap TerpPlanner)  # they read these too: regenerate when they change
    add_custom_command(OUTPUT ${CATKIN_DEVEL_PREFIX}/include/terp/${_cfg}Config.h APPEND
      DEPENDS ${PROJECT_SOURCE_DIR}/cfg/terp_cfg.py ${PROJECT_SOURCE_DIR}/config/param_fields.json)
  endforeach()
  catkin_package(
    INCLUDE_DIRS terp_common/include terp_costmap_layer/core/include terp_local_planner/core/include
    LIBRARIES terp_torchscript terp_costmap_core terp_planner_core
    CATKIN_DEPENDS ${TERP_ROS_COMPONENTS} message_runtime
    DEPENDS EIGEN3 PCL OCTOMAP)
else()
  enable_testing()
endif()

add_subdirectory(terp_common)
add_subdirectory(terp_costmap_layer)
add_subdirectory(terp_local_planner)
if(TERP_BUILD_PYTHON)
  add_subdirectory(terp_training)
endif()
terp_check_links(terp_planner_core)
if(TERP_BUILD_TESTS)
  add_test(NAME test_link_check COMMAND ${CMAKE_COMMAND} -P
    ${PROJECT_SOURCE_DIR}/test/cmake/test_link_check.cmake)
endif()

# rostests of the nodes (test/ros): registered with catkin, so ctest runs them in the catkin build.
if(catkin_FOUND AND CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  add_rostest(test/ros/costmap_node_io.test)
  add_rostest(test/ros/costmap_tf_gap.test)
  add_rostest(test/ros/planner_node_io.test)
  add_rostest(test/ros/planner_goal_lethal.test)
  add_rostest(test/ros/params_in_force.test)
  add_rostest(test/ros/sim_closed_loop.test)
  add_rostest(test/ros/sim_obstacles.test)
  add_rostest(test/ros/sim_obstacles_blind.test)
  add_rostest(test/ros/sim_obstacles_yield.test)
  add_rostest(test/ros/sim_hazard_task.test)
  # The soak (make soak: an hour) for 2 minutes: nodes and control alive, cycles reported, an
  # episode ended, and its bounds held (--check: memory slope, deadline, work per cycle). On flat
  # ground without moving obstacles: the planner's work follows the obstacle points near it
  # (up to 13 x its median in the committed hour, results/soak; on medium terrain the laser
  # ring's hits on slopes alone reached 6.9 x), and a 2-minute run not in lockstep meets them at
  # no fixed time. The memory bound is a runaway's, 500 MB/h (17 MB in the 2 minutes, 14 kB a
  # 100 ms cycle, less than one 40 x 40 frame's cost, E, lethal and observed, 16 kB): a node's
  # RSS moves by 2-3 MB within a minute as malloc takes and returns memory (137.1 -> 139.4 ->
  # 137.8 MB in a local run; 138.9 -> 141.3 MB in CI at 4f18d77, read as 126 MB/h), so 2
  # minutes cannot resolve a slow leak. The hour (make soak, results/soak) holds 20 MB/h.
  # python3 of the venv on PATH, as for the bridge (make rostest activates it).
  add_test(NAME soak_short COMMAND python3 -m terp_training.ros.soak --duration 120 --sample 20
    --family flat --obstacles 0 --max-slope 500 --check --out ${CMAKE_BINARY_DIR}/soak_short)
  set_tests_properties(soak_short PROPERTIES TIMEOUT 400)
  # What the planner makes of costmap_2d's and OccupancyGrid's cell values (no master needed).
  catkin_add_gtest(test_conversions test/ros/test_conversions.cpp)
  target_link_libraries(test_conversions terp_planner_ros)
  # The terrain frame from the cost-map's side to the planner's: equal to the in-process map.
  catkin_add_gtest(test_terrain_frame test/ros/test_terrain_frame.cpp)
  target_link_libraries(test_terrain_frame terp_planner_ros terp_costmap_ros)
  # The plugin XMLs against the built plugin libraries; reported as skipped (ctest's "Not Run"),
  # never as passed, where costmap_2d and nav_core are missing and the plugins were not built.
  if(TERP_COSTMAP_PLUGIN AND TERP_PLANNER_PLUGIN)
    # The test loads the plugins through pluginlib, as move_base does: it does not link them,
    # it only borrows their include paths (costmap_2d, nav_core, pluginlib).
    catkin_add_gtest(test_plugins test/ros/test_plugins.cpp)
    target_include_directories(test_plugins SYSTEM PRIVATE
      $<TARGET_PROPERTY:terp_costmap_layer_plugin,INTERFACE_INCLUDE_DIRECTORIES>
      $<TARGET_PROPERTY:terp_local_planner_plugin,INTERFACE_INCLUDE_DIRECTORIES>)
    target_link_libraries(test_plugins
      $<TARGET_PROPERTY:terp_costmap_layer_plugin,INTERFACE_LINK_LIBRARIES>)
    add_dependencies(test_plugins terp_costmap_layer_plugin terp_local_planner_plugin)
    find_package(move_base QUIET)
    if(move_base_FOUND)
      add_rostest(test/ros/sim_move_base.test)
      add_rostest(test/ros/sim_move_base_stale_cloud.test)
      add_rostest(test/ros/sim_move_base_obstacles.test)
      add_rostest(test/ros/sim_move_base_trap.test)
    endif()
  else()
    add_test(NAME test_plugins_skipped COMMAND sh -c
      "echo 'plugin XML test skipped: costmap_2d / nav_core not found, plugins not built'; exit 77")
    set_tests_properties(test_plugins_skipped PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endif()
