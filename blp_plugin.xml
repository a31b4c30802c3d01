<library path="lib/libterp_local_planner_plugin">
  <class name="terp_local_planner/TerpLocalPlannerROS" type="terp_local_planner::TerpLocalPlannerROS"
         base_class_type="nav_core::BaseLocalPlanner">
    <description>
      TERP's local planner: least-cost waypoints on the exploration arc by Dijkstra, adaptive
      exploration radius, and the DWA-RL velocity stage (classic DWA choice by default).
    </description>
  </class>
</library>
