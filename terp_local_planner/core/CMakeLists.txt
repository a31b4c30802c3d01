# terp_planner_core: the ROS-free local planner (least-cost waypoints by Dijkstra, Eq. 13-15, and
# the DWA-RL velocity stage). It links what both cores share and the TorchScript door, never the
# cost-map core (PCL, OctoMap): cmake/TerpLinkCheck.cmake holds it to that.
add_library(terp_planner_core
  src/params.cpp
  src/grid_dijkstra.cpp
  src/waypoint_selector.cpp
  src/dynamic_window.cpp
  src/rollout.cpp
  src/obstacle_tracker.cpp
  src/obstacle_frame_buffer.cpp
  src/critics/goal_distance_critic.cpp
  src/critics/path_distance_critic.cpp
  src/critics/terrain_cost_critic.cpp
  src/critics/obstacle_critic.cpp
  src/critics/tilt_critic.cpp
  src/stability.cpp
  src/kinematic_husky.cpp
  src/trajectory_scorer.cpp
  src/dwa_rl_observation.cpp
  src/velocity_policy.cpp
  src/velocity_stage.cpp
  src/local_planner.cpp
  src/planner_map.cpp
  src/ground_hits.cpp
  src/laser_scan.cpp
  src/route.cpp)
target_include_directories(terp_planner_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(terp_planner_core PUBLIC terp_common PRIVATE terp_torchscript)
target_compile_options(terp_planner_core PRIVATE -Wall -Wextra)

if(TERP_BUILD_TESTS)
  add_executable(test_planner_core test/test_waypoint_selector.cpp test/test_velocity_stage.cpp
    test/test_local_planner.cpp test/test_obstacle_frame_buffer.cpp
    test/test_stability.cpp test/test_planner_map.cpp test/test_ground_hits.cpp
    test/test_route.cpp test/test_kinematic_husky.cpp)
  target_link_libraries(test_planner_core PRIVATE terp_planner_core terp_torchscript GTest::gtest
    GTest::gtest_main)
  target_include_directories(test_planner_core PRIVATE ${PROJECT_SOURCE_DIR}/test/include)
  target_compile_definitions(test_planner_core PRIVATE
    TERP_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/test/fixtures"
    TERP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  add_test(NAME test_planner_core COMMAND test_planner_core --gtest_color=no)
endif()
