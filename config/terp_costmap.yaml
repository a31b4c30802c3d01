# terp_costmap_node (and the costmap_2d layer) under ~: any key of the cost-map core or of
# CostmapRosParams (docs/parameters.md); unknown keys stop the node at start-up. Unset keys keep the
# core's defaults; attention_model defaults to the shipped models/attention.pt.
min_cost_span: 1.0      # floor of the cost scaling span, as TERP uses it in the evaluation
slope_weight: 3.0       # [m] cost of a 45 deg slope, as TERP uses it in the evaluation
max_step: 0.13          # [m] steps higher than the chassis clearance are lethal, as in the evaluation
update_rate: 10.0       # [Hz] one cost-map per scan of the simulated VLP-16
cloud_timeout: 1.0      # [s] no cloud for longer: no cost-map (the planner then stops)
output_resolution: 0.25 # [m/cell] of the OccupancyGrid
