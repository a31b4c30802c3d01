#include "terp_local_planner/route.h"

#include <cmath>

#include "terp_local_planner/local_planner.h"
#include "terp_local_planner/waypoint_selector.h"

namespace terp_local_planner {

namespace {

Route failed(const std::string& why) {
  Route r;
  r.message = why;
  return r;
}

}  // namespace

Route planRoute(const CostMapView& map, const Eigen::Vector2d& robot, const Eigen::Vector2d& goal,
                const PlannerParams& params, const std::vector<Eigen::Vector2d>& current) {
  if (map.cost == nullptr || map.lethal == nullptr || map.cost->size() == 0) {
    return failed("the route's map is empty");
  }
  const int rows = static_cast<int>(map.cost->rows()), cols = static_cast<int>(map.cost->cols());
  if (map.lethal->rows() != rows || map.lethal->cols() != cols ||
      (map.observed != nullptr && (map.observed->rows() != rows || map.observed->cols() != cols)) ||
      (map.elevation != nullptr &&
       (map.elevation->rows() != rows || map.elevation->cols() != cols))) {
    return failed("the route's grids differ in shape");
  }
  if (!robot.allFinite() || !goal.allFinite()) return failed("the robot or the goal is not finite");
  const Cell start = map.mapping.cellOf(robot);
  if (!map.contains(start)) return failed("the robot lies outside the route's map");
  try {
    params.validate();
  } catch (const ParameterError& e) {
    return failed(e.what());
  }
  const double resolution = map.mapping.resolution();
  const auto unknown = static_cast<float>(params.route.unknown_cost);
  Grid cost(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const float v = (*map.cost)(r, c);
      if (!std::isfinite(v) || v < 0) return failed("the route's map has a bad cost");
      cost(r, c) = map.observed == nullptr || (*map.observed)(r, c) ? v : unknown;
    }
  }
  const MaskGrid blocked =
      blockedCells(*map.lethal, start, params.waypoint.inflation_radius, resolution);
  const PathTilt tilt = pathTilt(map, map.observed, params);
  const EdgeCost edge_cost = tiltEdgeCost(map.elevation ? &tilt : nullptr, rows, cols, start);

  const Cell goal_cell = map.mapping.cellOf(goal);
  const bool goal_inside = map.contains(goal_cell);
  const DijkstraResult d = gridDijkstra(
      cost, blocked, start, resolution, params.route.route_distance_weight,
      goal_inside ? std::vector<Cell>{goal_cell} : std::vector<Cell>{}, 0.0, edge_cost);
  Route route;
  route.cells_settled = d.settled;
  Cell end = goal_cell;
  if (goal_inside && std::isfinite(d.cost(goal_cell.row, goal_cell.col))) {
    route.reaches_goal = true;
  } else {
    // Exhaustive (the goal was no reachable target): the reachable cell nearest to the goal.
    end = d.nearestReachable(map.mapping.cellCoordinates(goal));
    route.message = !goal_inside ? "the goal lies outside the route's map"
                    : (*map.lethal)(goal_cell.row, goal_cell.col)
                        ? "the goal lies in a lethal cell"
                        : "the goal cannot be reached over the ground seen";
  }
  route.ok = true;
  route.cells = d.pathTo(end);
  route.cost = d.cost(end.row, end.col);
  if (route.reaches_goal && !current.empty() && params.route.route_hysteresis > 0 &&
      (current.back() - goal).norm() < 1e-9) {
    // The route followed, joined from the robot by the search's own path.
    const std::size_t nearest = nearestPlanPoint(current, robot);
    const Cell join = map.mapping.cellOf(current[nearest]);
    std::vector<Cell> kept = map.contains(join) ? d.pathTo(join) : std::vector<Cell>{};
    if (!kept.empty()) {
      for (std::size_t i = nearest + 1; i < current.size(); ++i) {
        kept.push_back(map.mapping.cellOf(current[i]));
      }
      const double kept_cost = gridPathCost(cost, blocked, kept, resolution,
                                            params.route.route_distance_weight, edge_cost);
      if (std::isfinite(kept_cost) &&
          !(route.cost < (1.0 - params.route.route_hysteresis) * kept_cost)) {
        route.cells = std::move(kept);
        route.cost = kept_cost;
        route.kept = true;
      }
    }
  }
  for (const Cell& c : route.cells) route.points.push_back(map.mapping.centreOf(c));
  if (route.reaches_goal) route.points.back() = goal;
  return route;
}

bool routeBlocked(const Route& route, const CostMapView& map, const Eigen::Vector2d& robot,
                  const PlannerParams& params) {
  if (!route.ok || route.points.empty() || map.cost == nullptr || map.lethal == nullptr) {
    return false;
  }
  const Cell start = map.mapping.cellOf(robot);
  if (!map.contains(start)) return false;
  const MaskGrid blocked =
      blockedCells(*map.lethal, start, params.waypoint.inflation_radius, map.mapping.resolution());
  for (std::size_t i = nearestPlanPoint(route.points, robot); i < route.points.size(); ++i) {
    const Cell c = map.mapping.cellOf(route.points[i]);
    if (map.contains(c) && blocked(c.row, c.col)) return true;
  }
  return false;
}

Eigen::AlignedBox2d routeBox(const Eigen::Vector2d& robot, const Eigen::Vector2d& goal,
                             const RouteParams& params) {
  const Eigen::Vector2d margin = Eigen::Vector2d::Constant(params.route_margin);
  return Eigen::AlignedBox2d(robot.cwiseMin(goal) - margin, robot.cwiseMax(goal) + margin);
}

std::vector<Eigen::Vector2d> routeToFollow(const Route& route, const Eigen::Vector2d& goal) {
  if (!route.ok || route.points.empty()) return {};
  std::vector<Eigen::Vector2d> points = route.points;
  if (!route.reaches_goal) points.push_back(goal);
  return points;
}

RouteTracker::RouteTracker(const PlannerParams& params) : params_(params) {
  params_.validate();
}

void RouteTracker::reset() {
  last_ = Route{};
  follow_.clear();
  goal_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  planned_at_ = -std::numeric_limits<double>::infinity();
  routes_ = 0;
  planned_ = false;
}

const std::vector<Eigen::Vector2d>& RouteTracker::update(const CostMapView& map,
                                                         const Eigen::Vector2d& robot,
                                                         const Eigen::Vector2d& goal, double t) {
  // A goal that is not the kept one's (NaN for none) makes the route due at once.
  bool due =
      !((goal - goal_).norm() <= 1e-9) || t - planned_at_ >= params_.route.route_period - 1e-9;
  if (!due && !follow_.empty()) {
    Route followed;
    followed.ok = true;
    followed.points = follow_;
    due = routeBlocked(followed, map, robot, params_);
  }
  planned_ = due;
  if (!due) return follow_;
  // The route followed is offered for keeping (route_hysteresis) where it ends at the goal.
  const bool keep = last_.reaches_goal && (goal - goal_).norm() <= 1e-9;
  last_ = planRoute(map, robot, goal, params_, keep ? follow_ : std::vector<Eigen::Vector2d>{});
  goal_ = goal;
  planned_at_ = t;
  ++routes_;
  follow_ = routeToFollow(last_, goal);
  return follow_;
}

}  // namespace terp_local_planner
