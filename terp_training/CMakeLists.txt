# terp_training._terp_core: the one binding module through which Python reaches the C++ cores.
# It is written next to the Python sources so that an editable install of terp_training finds it.
find_package(Python3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 2.6 CONFIG REQUIRED)
pybind11_add_module(_terp_core
  bindings/module.cpp
  bindings/costmap_bindings.cpp
  bindings/planner_bindings.cpp
  bindings/sim_bindings.cpp)
target_link_libraries(_terp_core PRIVATE terp_costmap_core terp_planner_core)
# The ROS side's parameter structs are ROS-free headers: the module lists them too.
target_include_directories(_terp_core PRIVATE
  ${PROJECT_SOURCE_DIR}/terp_costmap_layer/ros/include ${PROJECT_SOURCE_DIR}/terp_local_planner/ros/include)
set_target_properties(_terp_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/terp_training")
