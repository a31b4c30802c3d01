# terp_costmap_core: the ROS-free perception chain (cloud -> elevation map -> E_N -> A -> C).
add_library(terp_costmap_core
  src/params.cpp
  src/terrain_features.cpp
  src/voxel_filter.cpp
  src/elevation_mapper.cpp
  src/attention_model.cpp
  src/cost_map.cpp
  src/terrain_costmap.cpp
  src/terrain_memory.cpp
  src/motion_tracker.cpp
  src/scan_simulator.cpp)
target_include_directories(terp_costmap_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(terp_costmap_core SYSTEM PUBLIC
  ${PCL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(terp_costmap_core PUBLIC terp_common terp_torchscript Eigen3::Eigen ${PCL_LIBRARIES}
  ${OCTOMAP_LIBRARIES})
target_compile_options(terp_costmap_core PRIVATE -Wall -Wextra)

if(TERP_BUILD_TESTS)
  add_executable(test_costmap_core
    test/test_params.cpp
    test/test_terrain_features.cpp
    test/test_elevation_mapper.cpp
    test/test_clearing.cpp
    test/test_moving_obstacles.cpp
    test/test_column_window.cpp
    test/test_scan_simulator.cpp
    test/test_cost_map.cpp
    test/test_attention_model.cpp
    test/test_terrain_costmap.cpp
    test/test_terrain_memory.cpp)
  target_link_libraries(test_costmap_core PRIVATE terp_costmap_core GTest::gtest GTest::gtest_main)
  target_include_directories(test_costmap_core PRIVATE ${PROJECT_SOURCE_DIR}/test/include)
  target_compile_definitions(test_costmap_core PRIVATE
    TERP_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/test/fixtures"
    TERP_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
    TERP_TORCH_FOUND=$<BOOL:${TERP_TORCH_FOUND}>)
  add_test(NAME test_costmap_core COMMAND test_costmap_core --gtest_color=no)
endif()

if(TERP_BUILD_BENCHMARKS)
  add_executable(bench_costmap bench/bench_costmap.cpp)
  target_link_libraries(bench_costmap PRIVATE terp_costmap_core)
endif()
