# The planner core's ROS side (terp_planner_ros: shared by the node and the nav_core plugin) and
# the standalone terp_planner_node. Built only as a catkin package.
add_library(terp_planner_ros src/planner_conversions.cpp src/planner_factory.cpp
  src/scan_obstacles.cpp)
target_include_directories(terp_planner_ros PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/terp_common/ros/include>)
target_include_directories(terp_planner_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_link_libraries(terp_planner_ros PUBLIC terp_planner_core terp_frame_registry ${catkin_LIBRARIES})
target_compile_options(terp_planner_ros PRIVATE -Wall -Wextra)
# The generated dynamic_reconfigure headers (devel/include/terp/*Config.h).
target_include_directories(terp_planner_ros PUBLIC ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})
add_dependencies(terp_planner_ros ${PROJECT_NAME}_gencfg ${PROJECT_NAME}_generate_messages_cpp)

add_executable(terp_planner_node src/terp_planner_node.cpp)
target_link_libraries(terp_planner_node PRIVATE terp_planner_ros)
target_compile_options(terp_planner_node PRIVATE -Wall -Wextra)

install(TARGETS terp_planner_core terp_planner_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS terp_planner_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# The nav_core planner plugins (local and global, one library), only where nav_core and costmap_2d are found (Debian 12
# packages neither).
find_package(nav_core QUIET)
find_package(costmap_2d QUIET)
find_package(pluginlib QUIET)
if(nav_core_FOUND AND costmap_2d_FOUND AND pluginlib_FOUND)
  message(STATUS "terp: nav_core found: building the TerpLocalPlannerROS and TerpGlobalPlanner "
                 "plugins")
  add_library(terp_local_planner_plugin src/terp_local_planner_ros.cpp
    src/terp_global_planner.cpp)
  target_include_directories(terp_local_planner_plugin SYSTEM PUBLIC
    ${nav_core_INCLUDE_DIRS} ${costmap_2d_INCLUDE_DIRS} ${pluginlib_INCLUDE_DIRS})
  target_link_libraries(terp_local_planner_plugin PUBLIC terp_planner_ros
    ${nav_core_LIBRARIES} ${costmap_2d_LIBRARIES} ${pluginlib_LIBRARIES})
  target_compile_options(terp_local_planner_plugin PRIVATE -Wall -Wextra)
  install(TARGETS terp_local_planner_plugin LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
  set(TERP_PLANNER_PLUGIN ON CACHE INTERNAL "the nav_core planner plugin is built")
else()
  message(STATUS "terp: nav_core NOT found: the TerpLocalPlannerROS plugin is not built "
                 "(terp_planner_node is); build nav_core and costmap_2d in the workspace to get it")
  set(TERP_PLANNER_PLUGIN OFF CACHE INTERNAL "the nav_core planner plugin is built")
endif()
