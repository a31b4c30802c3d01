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
  <!-- The plugin's LaserScan topic (its obstacle frames); laser:=false takes none. -->
  <arg name="laser" default="true"/>
  <!-- The bridge waits each step for move_base's command (no cost-map to wait for: the layer
       computes in costmap_2d's update thread, on ROS time; no command in warmup, where move_base
       may have no plan yet, and at most 1 s, as after move_base gave up), and the local costmap
       updates every step: the pace is move_base's, whatever the machine's load. Closer to
       repeatable than without, not exact: the update and controller threads wake on the same
       tick in either order (terp_training.ros.sim_bridge: lockstep). -->
  <arg name="lockstep" default="false"/>
  <!-- sim.launch's: the benchmark's episode, and a yaml of planner parameters -->
  <arg name="benchmark_split" default=""/>
  <arg name="benchmark_index" default="0"/>
  <arg name="benchmark_time_limit" default="120.0"/>
  <arg name="planner_params" default=""/>
  <!-- sim.launch's attention model (the layer's in both costmaps; TERP's default, uniform) -->
  <arg name="attention_model" default="uniform"/>
  <param name="use_sim_time" value="true"/>

  <node pkg="terp" type="terp_sim_bridge" name="terp_sim_bridge" output="screen" required="true">
    <param name="family" value="$(arg family)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="warmup" value="5.0"/>
    <param name="cloud_until" value="$(arg cloud_until)"/>
    <param name="obstacles" value="$(arg obstacles)"/>
    <param name="held_out" value="$(arg held_out)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="lockstep_map_topic" value=""/>
    <param name="lockstep_tf_listeners" value="1"/>
    <param name="lockstep_idle_cmd" value="false"/>
    <param name="lockstep_timeout" value="1.0"/>
    <param name="benchmark_split" value="$(arg benchmark_split)"/>
    <param name="benchmark_index" value="$(arg benchmark_index)"/>
    <param name="benchmark_time_limit" value="$(arg benchmark_time_limit)"/>
    <remap from="goal" to="/move_base_simple/goal"/>
  </node>

  <include file="$(find terp)/launch/move_base_terp.launch">
    <arg name="cloud" value="/points"/>
  </include>
  <!-- the simulated robot's frame on the ground is base_footprint -->
  <param name="move_base/local_costmap/robot_base_frame" value="base_footprint"/>
  <param name="move_base/global_costmap/robot_base_frame" value="base_footprint"/>
  <param unless="$(arg laser)" name="move_base/TerpLocalPlannerROS/scan_topic" value=""/>
  <param name="move_base/local_costmap/terp_terrain/attention_model" value="$(arg attention_model)"/>
  <param name="move_base/global_costmap/terp_terrain/attention_model" value="$(arg attention_model)"/>
  <rosparam if="$(eval planner_params != '')" ns="move_base/TerpLocalPlannerROS"
            file="$(arg planner_params)" command="load"/>
  <param if="$(arg lockstep)" name="move_base/local_costmap/update_frequency" value="10.0"/>
</launch>
