<!-- The closed loop through ROS: the simulated Husky (terp_sim_bridge) on a seeded terrain, TERP's
     cost-map and planner nodes, and the episode's goal; everything on the bridge's /clock.
     roslaunch terp sim.launch family:=high seed:=3 rviz:=true
     roslaunch terp sim.launch family:=flat seed:=1 obstacles:=2     (crossing obstacles, laser)
     Needs the project's venv on PATH (source .venv/bin/activate) for the bridge. -->
<launch>
  <arg name="family" default="medium"/>
  <arg name="seed" default="0"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="attention_model" default="$(find terp)/models/attention.pt"/>
  <arg name="rviz" default="false"/>
  <!-- Moving obstacles crossing the start-goal line, and the planner's LaserScan topic of them
       ("" runs the velocity stage on the cost-map alone). -->
  <arg name="obstacles" default="0"/>
  <!-- Episodes one after another (0: until shut down; terp_training.soak runs it so). -->
  <arg name="episodes" default="1"/>
  <arg name="scan_topic" default="/scan"/>

  <param name="use_sim_time" value="true"/>

  <node pkg="terp" type="terp_sim_bridge" name="terp_sim_bridge" output="screen" required="true">
    <param name="family" value="$(arg family)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="obstacles" value="$(arg obstacles)"/>
    <param name="episodes" value="$(arg episodes)"/>
  </node>

  <node pkg="terp" type="terp_costmap_node" name="terp_costmap" output="screen" required="true">
    <rosparam file="$(find terp)/config/terp_costmap.yaml" command="load"/>
    <param name="attention_model" value="$(arg attention_model)"/>
    <param name="robot_frame" value="base_footprint"/>
    <remap from="~cloud" to="/points"/>
  </node>

  <node pkg="terp" type="terp_planner_node" name="terp_planner" output="screen" required="true">
    <rosparam file="$(find terp)/config/terp_planner.yaml" command="load"/>
    <param name="scan_topic" value="$(arg scan_topic)"/>
    <remap from="costmap" to="/terp_costmap/costmap"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find terp)/launch/terp.rviz"/>
</launch>
