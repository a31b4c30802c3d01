<?xml version="1.0"?>
<package format="3">
  <name>terp</name>
  <version>0.1.0</version>
  <description>
    TERP: terrain-aware navigation for ground robots on uneven outdoor terrain (Weerakoon et al.,
    ICRA 2022): an attention-weighted elevation cost-map (costmap_2d layer) and a least-cost
    waypoint + DWA-RL local planner (nav_core plugin), with ROS-free C++ cores and a Python
    training side.
  </description>
  <maintainer email="terp-maintainers@users.noreply.github.com">TERP maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>eigen</depend>
  <depend>libpcl-all-dev</depend>
  <depend>octomap</depend>
  <build_depend>pybind11-dev</build_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <!-- Optional: the costmap_2d layer and nav_core planner plugins are built only where these are
       found (Debian 12 packages neither); the standalone nodes need none of them. -->
  <!-- (pluginlib finds exported plugins only in packages that depend on the base's package) -->
  <depend>pluginlib</depend>
  <depend>costmap_2d</depend>
  <depend>nav_core</depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>

  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>

  <export>
    <costmap_2d plugin="${prefix}/costmap_plugins.xml"/>
    <nav_core plugin="${prefix}/blp_plugin.xml"/>
  </export>
</package>
