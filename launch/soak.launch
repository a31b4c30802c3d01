<!-- The soak's graph (terp_training.ros.soak, make soak): sim.launch running episode after episode,
     and its control, terp_cycle_probe, repeating one fixed cost-map cycle beside the nodes so
     that the machine's share of their slow cycles is measured, not guessed.
     roslaunch terp soak.launch obstacles:=2 -->
<launch>
  <arg name="family" default="medium"/>
  <arg name="seed" default="0"/>
  <arg name="obstacles" default="2"/>
  <!-- A learned mask, unlike sim.launch's default: the soak keeps libtorch's inference running
       for its whole length. -->
  <arg name="attention_model" default="$(find terp)/models/attention.pt"/>

  <include file="$(find terp)/launch/sim.launch">
    <arg name="family" value="$(arg family)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="obstacles" value="$(arg obstacles)"/>
    <arg name="attention_model" value="$(arg attention_model)"/>
    <arg name="episodes" value="0"/>
  </include>

  <node pkg="terp" type="terp_cycle_probe" name="terp_cycle_probe" output="screen" required="true">
    <param name="attention_model" value="$(arg attention_model)"/>
    <param name="rate" value="10.0"/>
  </node>
</launch>
