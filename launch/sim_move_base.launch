<!-- The simulated Husky driven by move_base with TERP's plugins (the terrain layer in both
     costmaps, TERP as the local planner): how the plugins were tried in a real move_base. Needs
     move_base, costmap_2d, nav_core and navfn built in the workspace.
     roslaunch terp sim_move_base.launch family:=medium seed:=1 -->
<launch>
  <arg name="family" default="medium"/>
  <arg name="seed" default="0"/>
  <arg name="real_time_factor" default="1.0"/>
  <!-- fault tests: the bridge's LiDAR stops this long into the episode (0: never) -->
  <arg name="cloud_until" default="0.0"/>
  <!-- moving obstacles crossing the start-goal line, and a held-out terrain (sim.launch's) -->
  <arg name="obstacles" default="0"/>
  <arg name="held_out" default="-1"/>
  <param name="use_sim_time" value="true"/>

  <node pkg="terp" type="terp_sim_bridge" name="terp_sim_bridge" output="screen" required="true">
    <param name="family" value="$(arg family)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="warmup" value="5.0"/>
    <param name="cloud_until" value="$(arg cloud_until)"/>
    <param name="obstacles" value="$(arg obstacles)"/>
    <param name="held_out" value="$(arg held_out)"/>
    <remap from="goal" to="/move_base_simple/goal"/>
  </node>

  <include file="$(find terp)/launch/move_base_terp.launch">
    <arg name="cloud" value="/points"/>
  </include>
  <!-- the simulated robot's frame on the ground is base_footprint -->
  <param name="move_base/local_costmap/robot_base_frame" value="base_footprint"/>
  <param name="move_base/global_costmap/robot_base_frame" value="base_footprint"/>
</launch>
