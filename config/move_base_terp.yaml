# move_base with TERP (load into move_base's namespace; launch/move_base_terp.launch does).
# The terrain layer goes into both costmaps; TERP is the local planner. Every key of the layer and
# the planner is listed in docs/parameters.md and docs/ros.md; unknown keys stop them at start-up.
base_local_planner: terp_local_planner/TerpLocalPlannerROS
# The route the benchmark's route setting follows: over the global costmap's TERP memory, planned
# again every route_period (1 s) and when blocked ahead; planner_frequency is how often that is
# checked, the control rate as in the benchmark (between re-plans the route kept is returned).
base_global_planner: terp_local_planner/TerpGlobalPlanner
controller_frequency: 10.0        # [Hz] TERP's velocity stage plans for a 0.1 s control period
planner_frequency: 10.0
recovery_behavior_enabled: true
# TERP backs off by itself when it makes no progress (recovery_window 5 s, within move_base's
# controller_patience of 15 s): its back-off is judged by the cost-map and the tilt checks. The
# default recoveries would rotate in place, blind to the tilt, so only the resets remain (they
# clear an obstacle layer, never TERP's terrain layer).
controller_patience: 15.0
recovery_behaviors:
  - {name: conservative_reset, type: clear_costmap_recovery/ClearCostmapRecovery}
  - {name: aggressive_reset, type: clear_costmap_recovery/ClearCostmapRecovery}

local_costmap:
  global_frame: odom
  robot_base_frame: base_footprint  # on the ground below the robot, as in the evaluation (a
                                  # frame above it needs the layer's robot_frame_height)
  rolling_window: true            # TERP's map is robot-centred: a 20 m x 20 m window
  track_unknown_space: true       # cells no layer wrote stay NO_INFORMATION (255), which TERP
                                  # reads as lethal; false would make them 0, the cheapest cells
  width: 20.0
  height: 20.0
  resolution: 0.25
  update_frequency: 5.0
  publish_frequency: 2.0
  transform_tolerance: 0.3
  plugins:
    - {name: terp_terrain, type: "terp_costmap_layer::TerpCostmapLayer"}
  terp_terrain:
    cloud_topic: /velodyne_points # absolute: the robot's LiDAR
    combination_method: max       # or overwrite
    # the cost keys keep the core's defaults, TERP's evaluated ones (docs/parameters.md)
    cloud_timeout: 1.0

global_costmap:                   # outdoors without a static map: a larger rolling window
  global_frame: odom
  robot_base_frame: base_footprint
  rolling_window: true
  track_unknown_space: true       # as above (TERP's route reads the memory itself: unknown_cost)
  width: 60.0
  height: 60.0
  resolution: 0.5
  update_frequency: 2.0
  publish_frequency: 0.5
  transform_tolerance: 0.3
  plugins:
    - {name: terp_terrain, type: "terp_costmap_layer::TerpCostmapLayer"}
  terp_terrain:
    cloud_topic: /velodyne_points
    combination_method: max
    mode: memory                  # the ground seen so far (the core's TerrainMemory, 200 m), not
                                  # the newest 20 m frame: a dead end stays, the route goes
                                  # round it; TerpGlobalPlanner plans over it (docs/ros.md)
    publish_debug: false

TerpLocalPlannerROS:              # the planner core's keys (docs/parameters.md); these are the defaults
  max_v: 0.65                     # [m/s]
  max_omega: 0.4                  # [rad/s]
  goal_tolerance: 1.0             # [m]
  # velocity_policy: unset = the shipped models/dwa_rl_policy.pt; "classic" = classic DWA
  odom_timeout: 0.5               # [s]
  scan_topic: scan                # sensor_msgs/LaserScan: the velocity stage's obstacle frames ("" for none)
  scan_timeout: 0.5               # [s] an older newest scan gives no frames

TerpGlobalPlanner:                # terrain_layer: global_costmap/terp_terrain; the core's keys
  planner_namespace: TerpLocalPlannerROS  # come from the local planner's: one set for both
