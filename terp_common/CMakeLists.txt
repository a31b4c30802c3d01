# What both cores share, ROS-free: the grid convention, the parameter machinery and the errors
# (terp_common, headers only), and the one door to libtorch (terp_torchscript).
add_library(terp_common INTERFACE)
target_include_directories(terp_common INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(terp_common INTERFACE Eigen3::Eigen)

# A shared library, so that libtorch is its private dependency: nothing that links
# terp_torchscript has libtorch on its own link line.
add_library(terp_torchscript SHARED src/shape.cpp)
target_link_libraries(terp_torchscript PUBLIC terp_common)
target_compile_options(terp_torchscript PRIVATE -Wall -Wextra)
if(TERP_TORCH_FOUND)
  target_sources(terp_torchscript PRIVATE src/torchscript_module.cpp)
  target_link_libraries(terp_torchscript PRIVATE ${TORCH_LIBRARIES})
  set_source_files_properties(src/torchscript_module.cpp PROPERTIES
    COMPILE_FLAGS "${TORCH_CXX_FLAGS}")
else()
  target_sources(terp_torchscript PRIVATE src/no_torchscript_module.cpp)
endif()

if(TERP_BUILD_TESTS)
  add_executable(test_common test/test_grid.cpp test/test_param_fields.cpp
    test/test_cycle_timer.cpp)
  target_link_libraries(test_common PRIVATE terp_common GTest::gtest GTest::gtest_main)
  add_test(NAME test_common COMMAND test_common --gtest_color=no)
endif()

if(catkin_FOUND)
  # The TERP layer's frames and memory for the TERP planners inside move_base
  # (terrain_frame_registry.h): shared, so that the plugins, loaded apart by pluginlib, share
  # its one registry.
  add_library(terp_frame_registry SHARED ros/src/terrain_frame_registry.cpp)
  target_include_directories(terp_frame_registry PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/ros/include>
    ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
  target_include_directories(terp_frame_registry SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
  target_link_libraries(terp_frame_registry PUBLIC terp_common)  # memory_window.h
  target_compile_options(terp_frame_registry PRIVATE -Wall -Wextra)
  add_dependencies(terp_frame_registry ${PROJECT_NAME}_generate_messages_cpp)
  install(TARGETS terp_torchscript terp_frame_registry
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
endif()
