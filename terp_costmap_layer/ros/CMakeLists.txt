# The cost-map core's ROS side (terp_costmap_ros: shared by the node and the costmap_2d layer)
# and the standalone terp_costmap_node. Built only as a catkin package.
add_library(terp_costmap_ros src/terrain_costmap_ros.cpp)
target_include_directories(terp_costmap_ros PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/terp_common/ros/include>)
target_include_directories(terp_costmap_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(terp_costmap_ros PUBLIC terp_costmap_core terp_frame_registry ${catkin_LIBRARIES})
target_compile_options(terp_costmap_ros PRIVATE -Wall -Wextra)
# The generated dynamic_reconfigure headers (devel/include/terp/*Config.h).
target_include_directories(terp_costmap_ros PUBLIC ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
add_dependencies(terp_costmap_ros ${PROJECT_NAME}_gencfg ${PROJECT_NAME}_generate_messages_cpp)

add_executable(terp_costmap_node src/terp_costmap_node.cpp)
target_link_libraries(terp_costmap_node PRIVATE terp_costmap_ros)
target_compile_options(terp_costmap_node PRIVATE -Wall -Wextra)
# The soak's control: one fixed cost-map cycle, repeated (launch/soak.launch).
add_executable(terp_cycle_probe src/terp_cycle_probe.cpp)
target_link_libraries(terp_cycle_probe PRIVATE terp_costmap_ros)
target_compile_options(terp_cycle_probe PRIVATE -Wall -Wextra)

install(TARGETS terp_costmap_core terp_costmap_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS terp_costmap_node terp_cycle_probe RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The costmap_2d layer plugin, only where costmap_2d is found (Debian 12 does not package it).
find_package(costmap_2d QUIET)
find_package(pluginlib QUIET)
if(costmap_2d_FOUND AND pluginlib_FOUND)
  message(STATUS "terp: costmap_2d found: building the TerpCostmapLayer plugin")
  add_library(terp_costmap_layer_plugin src/terp_costmap_layer.cpp)
  target_include_directories(terp_costmap_layer_plugin SYSTEM PUBLIC
    ${costmap_2d_INCLUDE_DIRS} ${pluginlib_INCLUDE_DIRS})
  target_link_libraries(terp_costmap_layer_plugin PUBLIC terp_costmap_ros
    ${costmap_2d_LIBRARIES} ${pluginlib_LIBRARIES})
  target_compile_options(terp_costmap_layer_plugin PRIVATE -Wall -Wextra)
  install(TARGETS terp_costmap_layer_plugin LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
  set(TERP_COSTMAP_PLUGIN ON CACHE INTERNAL "the costmap_2d layer plugin is built")
else()
  message(STATUS "terp: costmap_2d NOT found: the TerpCostmapLayer plugin is not built "
                 "(terp_costmap_node is); build costmap_2d in the workspace to get it")
  set(TERP_COSTMAP_PLUGIN OFF CACHE INTERNAL "the costmap_2d layer plugin is built")
endif()
