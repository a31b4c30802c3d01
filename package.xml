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
  <depend>eigen</depend>
  <depend>libpcl-all-dev</depend>
  <depend>octomap</depend>
  <build_depend>pybind11-dev</build_depend>

  <test_depend>gtest</test_depend>
</package>
