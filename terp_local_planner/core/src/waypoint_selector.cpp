#include "terp_local_planner/waypoint_selector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace terp_local_planner {

namespace {

constexpr double kDeg = M_PI / 180.0;

WaypointResult invalid(const std::string& why) {
  WaypointResult r;
  r.status = WaypointStatus::kInvalidInput;
  r.message = why;
  return r;
}

// Mean of C over the cells whose centres lie within `radius` cells of the robot.
double discMean(const Grid& cost, const Cell& robot, double radius_cells) {
  double sum = 0;
  int count = 0;
  const int reach = static_cast<int>(std::ceil(radius_cells));
  for (int r = std::max(0, robot.row - reach);
       r <= std::min<int>(cost.rows() - 1, robot.row + reach); ++r) {
    for (int c = std::max(0, robot.col - reach);
         c <= std::min<int>(cost.cols() - 1, robot.col + reach); ++c) {
      if (std::hypot(r - robot.row, c - robot.col) <= radius_cells) {
        sum += cost(r, c);
        ++count;
      }
    }
  }
  return count ? sum / count : 0.0;
}

// A candidate's distance to the goal [cells] (Eq. 14's tie-break).
double cellsToGoal(const Eigen::Vector2d& goal, const Cell& c) {
  return std::hypot(goal.x() - c.row, goal.y() - c.col);
}

// What a candidate adds to its path cost: progress_weight x the metres it leaves to the goal.
double progressCost(const Eigen::Vector2d& goal, const Cell& c, const WaypointParams& params,
                    double resolution) {
  return params.progress_weight * resolution * cellsToGoal(goal, c);
}

// Eq. 13-14 over one candidate set: the reachable cells of minimum cost (the path cost plus
// progressCost()), then the one nearest the goal (then the smallest (row, col)). Returns false
// if none is reachable.
bool leastCost(const DijkstraResult& d, const std::vector<Cell>& candidates,
               const Eigen::Vector2d& goal, const WaypointParams& params, double resolution,
               Cell& best) {
  const auto cost = [&](const Cell& c) {
    return d.cost(c.row, c.col) + progressCost(goal, c, params, resolution);
  };
  double min_cost = std::numeric_limits<double>::infinity();
  for (const Cell& c : candidates) min_cost = std::min(min_cost, cost(c));
  if (!std::isfinite(min_cost)) return false;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const Cell& c : candidates) {  // candidates are ordered, so ties keep the first
    if (cost(c) > min_cost + params.tie_tolerance) continue;
    const double distance = cellsToGoal(goal, c);
    if (distance < best_distance) {
      best_distance = distance;
      best = c;
    }
  }
  return true;
}

}  // namespace

const char* toString(WaypointStatus status) {
  switch (status) {
    case WaypointStatus::kArc:
      return "arc";
    case WaypointStatus::kWidenedArc:
      return "widened_arc";
    case WaypointStatus::kRearArc:
      return "rear_arc";
    case WaypointStatus::kGoal:
      return "goal";
    case WaypointStatus::kNearestToGoal:
      return "nearest_to_goal";
    case WaypointStatus::kNoSafeWaypoint:
      return "no_safe_waypoint";
    case WaypointStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

MaskGrid inflateLethal(const MaskGrid& lethal, double radius, double resolution) {
  if (!(radius > 0)) return lethal;
  // The offsets (i, j) [cells] whose centre lies within `radius` of a lethal cell's square: the
  // footprint test of the velocity stage's terrain critic, at the cell centres a path runs on.
  const int reach = static_cast<int>(std::ceil(radius / resolution + 0.5));
  std::vector<std::pair<int, int>> offsets;
  for (int i = -reach; i <= reach; ++i) {
    for (int j = -reach; j <= reach; ++j) {
      if (terp_common::distanceToCellSquare(i, j) * resolution < radius) offsets.emplace_back(i, j);
    }
  }
  const int rows = static_cast<int>(lethal.rows()), cols = static_cast<int>(lethal.cols());
  MaskGrid out = lethal;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (!lethal(r, c)) continue;
      for (const auto& [i, j] : offsets) {
        if (r + i >= 0 && r + i < rows && c + j >= 0 && c + j < cols) out(r + i, c + j) = true;
      }
    }
  }
  return out;
}

PathTilt pathTilt(const CostMapView& map, const MaskGrid* observed, const PlannerParams& params) {
  PathTilt tilt;
  tilt.elevation = map.elevation;
  tilt.observed = observed;
  tilt.mapping = map.mapping;
  tilt.wheels = {params.velocity.wheelbase, params.velocity.track};
  tilt.roll_limit = params.velocity.rollLimit();
  tilt.pitch_limit = params.velocity.pitchLimit();
  tilt.weight = params.waypoint.tilt_weight;
  return tilt;
}

MaskGrid blockedCells(const MaskGrid& lethal, const Cell& robot, double inflation_radius,
                      double resolution) {
  MaskGrid blocked = inflateLethal(lethal, inflation_radius, resolution);
  const int rows = static_cast<int>(lethal.rows()), cols = static_cast<int>(lethal.cols());
  const int escape = static_cast<int>(std::ceil(inflation_radius / resolution)) + 1;
  for (int r = std::max(0, robot.row - escape); r <= std::min(rows - 1, robot.row + escape); ++r) {
    for (int c = std::max(0, robot.col - escape); c <= std::min(cols - 1, robot.col + escape);
         ++c) {
      if (std::hypot(r - robot.row, c - robot.col) * resolution <= inflation_radius + resolution) {
        blocked(r, c) = lethal(r, c);
      }
    }
  }
  return blocked;
}

EdgeCost tiltEdgeCost(const PathTilt* tilt, int rows, int cols, const Cell& robot) {
  if (tilt == nullptr || tilt->elevation == nullptr || tilt->elevation->rows() != rows ||
      tilt->elevation->cols() != cols || !(tilt->roll_limit > 0) || !(tilt->pitch_limit > 0) ||
      (tilt->observed != nullptr &&
       (tilt->observed->rows() != rows || tilt->observed->cols() != cols))) {
    return nullptr;
  }
  return [tilt, robot](const Cell& from, int dr, int dc) {
    const CellMapping& m = tilt->mapping;
    const Eigen::Vector2d a = m.centreOf(from), b = m.centreOf({from.row + dr, from.col + dc});
    const Eigen::Vector2d u = b - a;
    const auto t =
        predictTilt(*tilt->elevation, m,
                    {0.5 * (a.x() + b.x()), 0.5 * (a.y() + b.y()), std::atan2(u.y(), u.x())},
                    tilt->wheels, tilt->observed);
    if (!t) return 0.0;
    const double worst = tiltRatio(*t, tilt->roll_limit, tilt->pitch_limit);
    if (worst > 1.0 && from != robot) return std::numeric_limits<double>::infinity();
    return tilt->weight * std::min(worst, 1.0) * std::min(worst, 1.0);
  };
}

double explorationRadius(double mean_cost, double sensing_radius, const WaypointParams& params) {
  const double upper = std::min(params.max_radius, sensing_radius);
  const double r = mean_cost > 0 ? params.k1 + params.k2 / mean_cost : upper;
  return std::clamp(r, std::min(params.min_radius, upper), upper);
}

std::vector<Cell> arcCells(int rows, int cols, const Cell& robot, const Eigen::Vector2d& goal,
                           double radius, double resolution, double min_angle, double max_angle) {
  std::vector<Cell> out;
  const double radius_cells = radius / resolution;
  const Eigen::Vector2d g(goal.x() - robot.row, goal.y() - robot.col);
  const int reach = static_cast<int>(std::ceil(radius_cells + 0.5));
  for (int r = std::max(0, robot.row - reach); r <= std::min(rows - 1, robot.row + reach); ++r) {
    for (int c = std::max(0, robot.col - reach); c <= std::min(cols - 1, robot.col + reach); ++c) {
      const Eigen::Vector2d v(r - robot.row, c - robot.col);
      const double d = v.norm();
      if (d < radius_cells - 0.5 || d >= radius_cells + 0.5) continue;
      const double angle = std::abs(std::atan2(g.x() * v.y() - g.y() * v.x(), g.dot(v)));
      if (angle > min_angle && angle <= max_angle) out.push_back({r, c});
    }
  }
  return out;
}

WaypointResult selectWaypoint(const Grid& cost, const MaskGrid& lethal, double resolution,
                              const Cell& robot, const Eigen::Vector2d& goal,
                              const WaypointParams& params, const PathTilt* tilt) {
  const int rows = static_cast<int>(cost.rows()), cols = static_cast<int>(cost.cols());
  if (rows == 0 || cols == 0) return invalid("the cost-map is empty");
  if (lethal.rows() != rows || lethal.cols() != cols) {
    return invalid("the cost-map and its lethal mask differ in shape");
  }
  if (!(resolution > 0)) return invalid("the resolution must be positive");
  if (!goal.allFinite()) return invalid("the goal is not finite");
  if (robot.row < 0 || robot.row >= rows || robot.col < 0 || robot.col >= cols) {
    return invalid("the robot lies outside the cost-map");
  }
  if (!cost.allFinite() || cost.minCoeff() < 0.f) {
    return invalid("the cost-map has negative or non-finite costs");
  }
  try {
    params.validate();
  } catch (const ParameterError& e) {
    return invalid(e.what());
  }

  WaypointResult result;
  const int edge = std::min({robot.row, robot.col, rows - 1 - robot.row, cols - 1 - robot.col});
  const double sensing_radius = edge * resolution;  // r_sense: the farthest full circle in the map
  if (sensing_radius < resolution) return invalid("the robot is on the edge of the cost-map");
  const double largest = std::min(params.max_radius, sensing_radius);
  result.mean_cost = discMean(cost, robot, largest / resolution);
  result.r_explore = explorationRadius(result.mean_cost, sensing_radius, params);

  const double half_gamma = 0.5 * params.gamma_explore * kDeg;
  const std::vector<Cell> a1 =
      arcCells(rows, cols, robot, goal, result.r_explore, resolution, -1.0, half_gamma);
  const std::vector<Cell> a2 =
      arcCells(rows, cols, robot, goal, result.r_explore, resolution, half_gamma, 2 * half_gamma);
  const Cell goal_cell{static_cast<int>(std::lround(goal.x())),
                       static_cast<int>(std::lround(goal.y()))};
  const bool goal_inside =
      goal_cell.row >= 0 && goal_cell.row < rows && goal_cell.col >= 0 && goal_cell.col < cols;
  // One search: towards the goal if it lies in the map, else towards A1, each A1 cell scored
  // as leastCost() does (its path cost plus the progress term), so that the search stops once
  // no unsettled cell can score within tie_tolerance of the best settled one; when nothing is
  // reachable it is exhaustive, and A1 / A2 are read off the same result.
  const std::vector<Cell> targets = goal_inside ? std::vector<Cell>{goal_cell} : a1;
  std::vector<double> offsets;
  if (!goal_inside && params.progress_weight > 0) {
    offsets.reserve(a1.size());
    for (const Cell& c : a1) offsets.push_back(progressCost(goal, c, params, resolution));
  }
  const MaskGrid blocked = blockedCells(lethal, robot, params.inflation_radius, resolution);
  const EdgeCost edge_cost = tiltEdgeCost(tilt, rows, cols, robot);
  const DijkstraResult d = gridDijkstra(cost, blocked, robot, resolution, params.distance_weight,
                                        targets, params.tie_tolerance, edge_cost, offsets);
  result.cells_settled = d.settled;
  const auto finish = [&](WaypointStatus status, const Cell& cell) {
    result.status = status;
    result.waypoint = cell;
    result.path = d.pathTo(cell);
    result.path_cost = d.cost(cell.row, cell.col);
    return result;
  };
  if (goal_inside && std::isfinite(d.cost(goal_cell.row, goal_cell.col))) {
    return finish(WaypointStatus::kGoal, goal_cell);
  }
  // Beyond the paper: a goal in a lethal cell would send the robot round and round it on arc
  // waypoints. It heads for the reachable cell nearest to the goal instead (ties: the cheaper
  // path), where the planner stops and says why; should the cell turn out free once seen from
  // nearer, the goal is planned to again. The search was exhaustive (its target unreachable).
  if (goal_inside && lethal(goal_cell.row, goal_cell.col)) {
    const Cell nearest = d.nearestReachable(goal);
    if (nearest.row >= 0) {
      result.message = "the goal lies in a lethal cell";
      return finish(WaypointStatus::kNearestToGoal, nearest);
    }
  }
  Cell best;
  result.candidates = a1;
  if (leastCost(d, a1, goal, params, resolution, best)) return finish(WaypointStatus::kArc, best);
  result.candidates = a2;
  if (leastCost(d, a2, goal, params, resolution, best)) {
    return finish(WaypointStatus::kWidenedArc, best);
  }
  // Deviation: the paper stops here. A robot whose way towards the goal is walled off (a
  // ridge, a curb) would then wait for ever; the rest of the circle lets it go round.
  result.candidates =
      arcCells(rows, cols, robot, goal, result.r_explore, resolution, 2 * half_gamma, M_PI + 1e-9);
  if (leastCost(d, result.candidates, goal, params, resolution, best)) {
    return finish(WaypointStatus::kRearArc, best);
  }
  result.status = WaypointStatus::kNoSafeWaypoint;
  result.message = "no cell of the exploration circle is reachable";
  return result;
}

}  // namespace terp_local_planner
