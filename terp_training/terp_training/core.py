"""The C++ cores (cost-map and local planner), as seen from Python (numpy in, numpy out).

Everything here is implemented in C++ (``terp_costmap_layer/core``) and bound with pybind11, so
the simulator, training, evaluation and the robot run one implementation. Grids are n x n,
row-major, with the robot at cell (n/2, n/2), row index decreasing straight ahead and column
index decreasing to the robot's left.
"""

from terp_training._terp_core import (
    OBSERVATION_FEATURES,
    CellMapping,
    HeightfieldScene,
    KinematicHusky,
    KinematicHuskyState,
    LocalPlanner,
    ModelLoadError,
    ParameterError,
    RouteTracker,
    TerrainCostmap,
    TerrainFrame,
    TerrainMemory,
    TerrainSampler,
    VelocityStage,
    best_feasible_row,
    compute_cost_map,
    dynamic_window_samples,
    elevation_gradient,
    estimate_motion,
    executed_row,
    grid_dijkstra,
    heading_gradient_vector,
    laser_scan_points,
    nearest_neighbour_fill,
    normalized_elevation,
    paper_cost_params,
    param_fields,
    plan_local_goal,
    plan_route,
    planner_param_fields,
    resample_to_world,
    ros_param_fields,
    route_blocked,
    route_box,
    select_waypoint,
    simulate_scan,
    step_cells,
    torchscript_supported,
)

__all__ = [
    "OBSERVATION_FEATURES",
    "CellMapping",
    "HeightfieldScene",
    "KinematicHusky",
    "KinematicHuskyState",
    "LocalPlanner",
    "ModelLoadError",
    "ParameterError",
    "RouteTracker",
    "TerrainCostmap",
    "TerrainFrame",
    "TerrainMemory",
    "TerrainSampler",
    "VelocityStage",
    "best_feasible_row",
    "compute_cost_map",
    "dynamic_window_samples",
    "elevation_gradient",
    "estimate_motion",
    "executed_row",
    "grid_dijkstra",
    "heading_gradient_vector",
    "laser_scan_points",
    "nearest_neighbour_fill",
    "normalized_elevation",
    "paper_cost_params",
    "param_fields",
    "plan_local_goal",
    "plan_route",
    "planner_param_fields",
    "resample_to_world",
    "ros_param_fields",
    "route_blocked",
    "route_box",
    "select_waypoint",
    "simulate_scan",
    "step_cells",
    "torchscript_supported",
]


def default_params() -> dict[str, object]:
    """Every cost-map parameter with its default value."""
    return {field["name"]: field["default"] for field in param_fields()}


def default_planner_params() -> dict[str, object]:
    """Every local-planner parameter (planner, waypoint, velocity) with its default value."""
    return {field["name"]: field["default"] for field in planner_param_fields()}
