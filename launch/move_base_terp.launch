<!-- move_base with TERP's costmap layer and local planner (needs move_base, costmap_2d and
     nav_core built in the workspace, and the robot's cloud, odometry and tf).
     roslaunch terp move_base_terp.launch cloud:=/velodyne_points -->
<launch>
  <arg name="cloud" default="/velodyne_points"/>
  <arg name="odom" default="/odom"/>
  <arg name="cmd_vel" default="/cmd_vel"/>
  <node pkg="move_base" type="move_base" name="move_base" output="screen" respawn="false">
    <rosparam file="$(find terp)/config/move_base_terp.yaml" command="load"/>
    <param name="local_costmap/terp_terrain/cloud_topic" value="$(arg cloud)"/>
    <param name="global_costmap/terp_terrain/cloud_topic" value="$(arg cloud)"/>
    <remap from="odom" to="$(arg odom)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>
</launch>
