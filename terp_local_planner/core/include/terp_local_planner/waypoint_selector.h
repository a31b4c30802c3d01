// Least-cost waypoints on the exploration arc (paper Sec. IV-D, Eq. 13-15).
//
// The grid is any cost grid with square cells of `resolution` metres (TERP's heading-aligned
// cost-map, or a costmap_2d window). Positions are given in cell coordinates (row, col); the
// goal may be fractional and may lie outside the grid. Angles are measured in the (row, col)
// plane, so the same code serves grids of either handedness.
#pragma once

#include <string>
#include <vector>

#include "terp_local_planner/cost_map_view.h"
#include "terp_local_planner/grid_dijkstra.h"
#include "terp_local_planner/params.h"
#include "terp_local_planner/stability.h"

namespace terp_local_planner {

enum class WaypointStatus {
  kArc,             ///< the least-cost cell of the arc A1 (Eq. 13-14)
  kWidenedArc,      ///< every A1 cell was unreachable: the least-cost cell of A2 \ A1
  kRearArc,         ///< A2 unreachable too: the least-cost cell of the rest of the circle
  kGoal,            ///< the goal lies inside the grid and is reachable: planned to directly
  kNearestToGoal,   ///< the goal's cell is lethal: the reachable cell nearest to it (beyond the
                    ///< paper)
  kNoSafeWaypoint,  ///< nothing reachable on the whole circle: stop (never a made-up waypoint)
  kInvalidInput,    ///< see message
};
const char* toString(WaypointStatus status);

struct WaypointResult {
  WaypointStatus status = WaypointStatus::kInvalidInput;
  std::string message;            ///< why, for kNoSafeWaypoint, kNearestToGoal and kInvalidInput
  Cell waypoint;                  ///< valid when ok()
  double path_cost = 0;           ///< [cost x m] Dijkstra cost of `path`
  std::vector<Cell> path;         ///< least-cost path, robot cell first, waypoint last
  double r_explore = 0;           ///< [m] radius used (Eq. 15, clamped)
  double mean_cost = 0;           ///< mean C over the largest exploration disc (Eq. 15 input)
  std::vector<Cell> candidates;   ///< the candidate cells of the last arc tried
  std::size_t cells_settled = 0;  ///< cells the Dijkstra search settled (its work)
  bool ok() const {
    return status == WaypointStatus::kArc || status == WaypointStatus::kWidenedArc ||
           status == WaypointStatus::kRearArc || status == WaypointStatus::kGoal ||
           status == WaypointStatus::kNearestToGoal;
  }
};

/// The exploration radius of Eq. 15: k1 + k2 / mean(C over the disc of radius max_radius),
/// clamped to [min_radius, max_radius] and to `sensing_radius` [m]. A zero mean gives the maximum.
double explorationRadius(double mean_cost, double sensing_radius, const WaypointParams& params);

/// Cells whose centres lie within half a cell of the circle of `radius` [m] around `robot` and
/// whose direction differs from the goal direction by more than `min_angle` and at most
/// `max_angle` [rad] (A1: 0 .. gamma/2; A2 \ A1: gamma/2 .. gamma). Cells outside the grid are
/// left out. Ordered by row, then column.
std::vector<Cell> arcCells(int rows, int cols, const Cell& robot, const Eigen::Vector2d& goal,
                           double radius, double resolution, double min_angle, double max_angle);

/// Lethal cells grown by `radius` [m]: every cell whose centre lies nearer than radius to a lethal
/// cell's square (as the velocity stage's footprint test reads the map).
MaskGrid inflateLethal(const MaskGrid& lethal, double radius, double resolution);

/// The robot's tilt along the path (beyond the paper), so that the waypoint and the velocity
/// stage's tilt check agree: each move from a cell to a neighbour is judged by predictTilt() at
/// its midpoint, heading along it. A move rolling beyond `roll_limit` or pitching beyond
/// `pitch_limit` is not taken (moves out of the robot's own cell excepted: it may leave where it
/// stands); others cost `weight` x max(roll / roll_limit, pitch / pitch_limit)^2 per metre.
struct PathTilt {
  const Grid* elevation = nullptr;     ///< E [m] of the cost grid's cells
  const MaskGrid* observed = nullptr;  ///< where E was measured (predictTilt()); null = all
  CellMapping mapping;                 ///< where the cost grid's cells lie
  WheelContacts wheels;
  double roll_limit = 0, pitch_limit = 0;  ///< [rad], > 0
  double weight = 0;                       ///< [cost/m] at the limit
};

/// The tilt judgement of path moves over `map` (its elevation, placed by its mapping) with the
/// robot's wheels, limits (the velocity stage's, less tilt_margin) and tilt_weight from
/// `params`; `observed` the cells whose E was measured (null: all). The waypoint search and the
/// route both judge by it.
PathTilt pathTilt(const CostMapView& map, const MaskGrid* observed, const PlannerParams& params);

/// The cells a path from `robot` may not enter: the lethal cells grown by `inflation_radius` [m]
/// (inflateLethal()), with the growth lifted within inflation_radius plus a cell of the robot,
/// so that a robot standing next to a lethal cell can leave. The waypoint search and the route
/// both block by it.
MaskGrid blockedCells(const MaskGrid& lethal, const Cell& robot, double inflation_radius,
                      double resolution);

/// The edge cost of `tilt` (PathTilt) for a search from `robot` over a rows x cols grid; null
/// (no tilt cost) when `tilt` is null, has no elevation, non-positive limits, or grids of
/// another shape. `tilt` must outlive the returned function.
EdgeCost tiltEdgeCost(const PathTilt* tilt, int rows, int cols, const Cell& robot);

/// Chooses the waypoint. `cost` is C >= 0 (e.g. scaled 0..100), `lethal` the impassable cells
/// (grown by inflation_radius, so paths keep the robot's footprint clear of them),
/// `robot` the robot's cell, `goal` the goal in (fractional) cell coordinates; `tilt`, if given,
/// judges the moves by the robot's tilt (PathTilt). Cells the inflation blocks but that are not
/// lethal stay passable within inflation_radius plus a cell of the robot, so a robot that stands
/// next to a lethal cell can leave. Never throws for bad data: it returns kInvalidInput with a
/// message (the caller stops the robot).
WaypointResult selectWaypoint(const Grid& cost, const MaskGrid& lethal, double resolution,
                              const Cell& robot, const Eigen::Vector2d& goal,
                              const WaypointParams& params, const PathTilt* tilt = nullptr);

}  // namespace terp_local_planner
