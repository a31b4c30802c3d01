<!-- The closed loop through ROS: the simulated Husky (terp_sim_bridge) on a seeded terrain, TERP's
     cost-map and planner nodes, and the episode's goal; everything on the bridge's /clock.
     roslaunch terp sim.launch family:=high seed:=3 rviz:=true
     roslaunch terp sim.launch family:=flat seed:=1 obstacles:=2     (crossing obstacles, laser)
     roslaunch terp sim.launch seed:=3 lockstep:=true real_time_factor:=0   (repeatable, fast)
     Needs the project's venv on PATH (source .venv/bin/activate) for the bridge. -->
<launch>
  <arg name="family" default="medium"/>
  <arg name="seed" default="0"/>
  <!-- The terrain of held-out seed 2**31 + held_out (the protocol's validation block: 0-39999);
       -1 draws it from seed. -->
  <arg name="held_out" default="-1"/>
  <arg name="real_time_factor" default="1.0"/>
  <!-- TERP's default, uniform: no learned mask arrived more often on validation
       (results/validation/probes/attention_ablation); the options are models/attention.pt (the
       paper's DDPG attention) and models/attention_tilt.pt. -->
  <arg name="attention_model" default="uniform"/>
  <arg name="rviz" default="false"/>
  <!-- Moving obstacles crossing the start-goal line. -->
  <arg name="obstacles" default="0"/>
  <!-- Episodes one after another (0: until shut down; terp_training.ros.soak runs it so). -->
  <arg name="episodes" default="1"/>
  <!-- The planner's LaserScan topic (its obstacle frames); laser:=false takes none, so the
       velocity stage sees the cost-map only. -->
  <arg name="scan_topic" default="/scan"/>
  <arg name="laser" default="true"/>
  <!-- Repeatable episodes: the bridge waits each step for the cost-map (computed per cloud) and
       the planner's command (terp_training.ros.sim_bridge: lockstep). -->
  <arg name="lockstep" default="false"/>
  <!-- The benchmark's episode instead of a drawn one (terp-eval runner ros): its block
       ("validation" or "test"), the scenario as family, its index and time limit. -->
  <arg name="benchmark_split" default=""/>
  <arg name="benchmark_index" default="0"/>
  <arg name="benchmark_time_limit" default="120.0"/>
  <!-- [s of sim time] the robot waits while clock and sensors run (terp-eval's runner ros: 0,
       so that the clouds are the in-process runner's, scan for scan) -->
  <arg name="warmup" default="3.0"/>
  <!-- A yaml of planner parameters over the shipped ones ("" for none). -->
  <arg name="planner_params" default=""/>

  <param name="use_sim_time" value="true"/>

  <node pkg="terp" type="terp_sim_bridge" name="terp_sim_bridge" output="screen" required="true">
    <param name="family" value="$(arg family)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="held_out" value="$(arg held_out)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="obstacles" value="$(arg obstacles)"/>
    <param name="episodes" value="$(arg episodes)"/>
    <param name="lockstep" value="$(arg lockstep)"/>
    <param name="benchmark_split" value="$(arg benchmark_split)"/>
    <param name="benchmark_index" value="$(arg benchmark_index)"/>
    <param name="benchmark_time_limit" value="$(arg benchmark_time_limit)"/>
    <param name="warmup" value="$(arg warmup)"/>
  </node>

  <node pkg="terp" type="terp_costmap_node" name="terp_costmap" output="screen" required="true">
    <rosparam file="$(find terp)/config/terp_costmap.yaml" command="load"/>
    <param name="attention_model" value="$(arg attention_model)"/>
    <param name="robot_frame" value="base_footprint"/>
    <param if="$(arg lockstep)" name="update_rate" value="0.0"/>
    <remap from="~cloud" to="/points"/>
  </node>

  <node pkg="terp" type="terp_planner_node" name="terp_planner" output="screen" required="true">
    <rosparam file="$(find terp)/config/terp_planner.yaml" command="load"/>
    <rosparam if="$(eval planner_params != '')" file="$(arg planner_params)" command="load"/>
    <param if="$(arg laser)" name="scan_topic" value="$(arg scan_topic)"/>
    <param unless="$(arg laser)" name="scan_topic" value=""/>
    <remap from="terrain_frame" to="/terp_costmap/terrain_frame"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find terp)/launch/terp.rviz"/>
</launch>
