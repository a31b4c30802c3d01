<library path="lib/libterp_local_planner_plugin">
  <class name="terp_local_planner/TerpLocalPlannerROS" type="terp_local_planner::TerpLocalPlannerROS"
         base_class_type="nav_core::BaseLocalPlanner">
    <description>
      TERP's local planner: least-cost waypoints on the exploration arc by Dijkstra, adaptive
      exploration radius, and the DWA-RL velocity stage (classic DWA choice by default).
    </description>
  </class>
  <class name="terp_local_planner/TerpGlobalPlanner" type="terp_local_planner::TerpGlobalPlanner"
         base_class_type="nav_core::BaseGlobalPlanner">
    <description>
      TERP's route: the least-cost path over the TERP layer's memory of the ground seen (its
      float cost, lethal cells and the tilt edge cost over E), planned again every route_period
      and when blocked ahead, as the benchmark's route setting plans it.
    </description>
  </class>
</library>
