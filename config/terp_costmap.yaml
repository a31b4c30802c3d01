# terp_costmap_node (and the costmap_2d layer) under ~: any key of the cost-map core or of
# CostmapRosParams (docs/parameters.md); unknown keys stop the node at start-up. Unset keys keep the
# core's defaults, which are what TERP was evaluated with (min_cost_span 1, slope_weight 3,
# max_step 0.13, max_face 0.15) and attention_model uniform: no learned mask arrived more often
# on validation (results/validation/probes/attention_ablation). The options are
# models/attention.pt (the paper's DDPG attention) and models/attention_tilt.pt (tilt-supervised).
update_rate: 10.0       # [Hz] one cost-map per scan of the simulated VLP-16
cloud_timeout: 1.0      # [s] no cloud for longer: no cost-map (the planner then stops)
output_resolution: 0.25 # [m/cell] of the OccupancyGrid
