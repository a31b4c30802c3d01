"""Benchmarks and stress runs of the cores, none of them a pass/fail test: the cost-map stages'
figures (costmap_plot), waypoint selection against scikit-image's MCP (planner), the
simulation's rates (sim), and random cloud/pose sequences through the cost-map core
(costmap_fuzz)."""
