# terp_planner_node (and the nav_core plugin) under ~: any key of the planner core or of
# PlannerRosParams (docs/parameters.md); unknown keys stop the node at start-up. Unset keys keep the
# core's defaults (the authors' Husky limits: 0.65 m/s, 0.4 rad/s).
control_rate: 10.0      # [Hz] cmd_vel
costmap_timeout: 1.0    # [s] an older cost-map stops the robot
odom_timeout: 0.5       # [s] older odometry stops the robot
# velocity_policy: unset = the shipped models/dwa_rl_policy.pt; "classic" = the classic DWA
# choice; or a TorchScript file
