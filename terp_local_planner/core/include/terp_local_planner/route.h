// The route (beyond the paper): the least-cost path from the robot to the goal over the ground
// seen so far (the cost-map core's TerrainMemory), which the local planner follows as it follows
// a global plan (LocalPlanner::setPlan). The paper's planner sees a 20 m window and keeps
// nothing: each re-plan forgets the dead end it has just left. Over the memory a dead end stays
// lethal, and so stays out of the route.
#pragma once

#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

#include "terp_local_planner/cost_map_view.h"
#include "terp_local_planner/params.h"

namespace terp_local_planner {

struct Route {
  bool ok = false;            ///< a route was found (to the goal, or towards it: reaches_goal)
  bool reaches_goal = false;  ///< it ends at the goal; else at the reachable cell nearest to it
  std::string message;        ///< why not ok, or why it stops short of the goal
  std::vector<Eigen::Vector2d> points;  ///< [m] cell centres from the robot's cell, then the goal
  std::vector<Cell> cells;              ///< the route's cells of the map it was planned on
  double cost = 0;                      ///< [cost x m] its Dijkstra cost
  std::size_t cells_settled = 0;        ///< the search's work
  bool kept = false;                    ///< the route followed was kept (planRoute()'s `current`)
};

/// The route from `robot` to `goal` [m, the map's frame] over `map`: Dijkstra (gridDijkstra with
/// the waypoint search's blocking, blockedCells() with inflation_radius, and the tilt edge cost
/// where the map carries its elevation) on the cost where observed and unknown_cost where not
/// (`map.observed`; null = all observed), plus route_distance_weight per metre. A goal outside
/// the map, in a blocked cell or walled off gives the route to the reachable cell nearest to it
/// (ties: the cheaper), with reaches_goal false. Never throws for bad data: ok false with the
/// reason.
///
/// `current`, if not empty, is the route being followed (its points [m], ending at `goal`). Two
/// ways of near-equal cost make a route that is planned again every second swap between them,
/// and the robot turns back and forth. So where the new route reaches the goal, `current` is
/// kept unless the new one costs less than (1 - route_hysteresis) times the kept one: the
/// search's path from the robot to the point of `current` nearest to it, then `current` from
/// there, costed over this map by the same moves (gridPathCost()). A `current` that enters a
/// blocked cell costs +inf and is never kept. The kept route has kept true and that cost.
Route planRoute(const CostMapView& map, const Eigen::Vector2d& robot, const Eigen::Vector2d& goal,
                const PlannerParams& params, const std::vector<Eigen::Vector2d>& current = {});

/// Whether the part of `route` ahead of `robot` [m] (from its point nearest to the robot on)
/// crosses a cell that `map` (any window of the same ground, e.g. a newer one) now blocks:
/// lethal, or within inflation_radius of a lethal cell, judged as blockedCells() does from the
/// robot's cell. Then the route is planned again.
bool routeBlocked(const Route& route, const CostMapView& map, const Eigen::Vector2d& robot,
                  const PlannerParams& params);

/// The box [m] the route is searched in: the box of the robot and the goal grown by
/// route_margin on every side.
Eigen::AlignedBox2d routeBox(const Eigen::Vector2d& robot, const Eigen::Vector2d& goal,
                             const RouteParams& params);

/// What the local planner follows of `route` towards `goal`: its points, and where it stops
/// short of the goal (reaches_goal false) the goal after them. The end of a plan is where a
/// planner stops, and the ground seen may be wrong (a kerb seen from afar); from near, the local
/// planner's own window decides. Empty where the route is not ok or has no points.
std::vector<Eigen::Vector2d> routeToFollow(const Route& route, const Eigen::Vector2d& goal);

/// The route of one drive to one goal, planned again when it is due: every route_period, at
/// once for a new goal, and whenever the ground ahead on it turns blocked (routeBlocked()). The
/// benchmark's route setting and the TERP global planner inside move_base both keep one, so a
/// robot follows the route the benchmark measured.
class RouteTracker {
 public:
  explicit RouteTracker(const PlannerParams& params);  ///< throws ParameterError for bad params

  /// Forgets the route (a new drive).
  void reset();
  /// What to follow at time `t` [s] from `robot` to `goal` [m, the map's frame] over `map` (the
  /// ground seen, in the box routeBox() gives): the route planned again if it is due, else the
  /// one kept (routeToFollow()). Empty while no route could be planned. `map.elevation` set:
  /// the route takes the tilt edge cost (TERP's own rule); null: not.
  const std::vector<Eigen::Vector2d>& update(const CostMapView& map, const Eigen::Vector2d& robot,
                                             const Eigen::Vector2d& goal, double t);
  const Route& last() const { return last_; }     ///< the newest planned route
  std::size_t routes() const { return routes_; }  ///< routes planned since reset()
  /// Whether the newest update() planned a route (else it kept the one followed).
  bool planned() const { return planned_; }

 private:
  PlannerParams params_;
  Route last_;
  std::vector<Eigen::Vector2d> follow_;
  Eigen::Vector2d goal_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  double planned_at_ = -std::numeric_limits<double>::infinity();
  std::size_t routes_ = 0;
  bool planned_ = false;
};

}  // namespace terp_local_planner
