# terp_planner_core: the ROS-free local planner (least-cost waypoints by Dijkstra, Eq. 13-15).
add_library(terp_planner_core
  src/params.cpp
  src/grid_dijkstra.cpp
  src/waypoint_selector.cpp
  src/velocity_stage.cpp
  src/local_planner.cpp)
target_include_directories(terp_planner_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# Shares the grid types and the parameter machinery of the cost-map core (headers only).
target_link_libraries(terp_planner_core PUBLIC terp_costmap_core)
target_compile_options(terp_planner_core PRIVATE -Wall -Wextra)

# libtorch behind one door, as in the cost-map core.
terp_torch_door(terp_planner_core src/torch_velocity_policy.cpp src/no_torch_velocity_policy.cpp)

if(TERP_BUILD_TESTS)
  add_executable(test_planner_core test/test_waypoint_selector.cpp test/test_velocity_stage.cpp
    test/test_local_planner.cpp)
  target_link_libraries(test_planner_core PRIVATE terp_planner_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_planner_core PRIVATE
    TERP_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/test/fixtures"
    TERP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  add_test(NAME test_planner_core COMMAND test_planner_core --gtest_color=no)
endif()
