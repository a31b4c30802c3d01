#include "terp_local_planner/critics/terrain_cost_critic.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace terp_local_planner {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

void TerrainCostCritic::prepare(const CriticContext& c, const RobotState& start) {
  start_distance_ = kInf;
  reach_ = 0;
  const double res = c.map.mapping.resolution();
  if (!(res > 0) || c.map.cost == nullptr || c.map.lethal == nullptr) return;
  reach_ = static_cast<int>(std::ceil(c.robot_radius / res)) + 1;
  const Eigen::Vector2d here(start.x, start.y);
  if (covers(here, c)) start_distance_ = lethalDistance(here, c);
}

// The squares of the cells around p, searched in fractional cell coordinates (a cell (r, c)
// spans [r - 0.5, r + 0.5] x [c - 0.5, c + 0.5]); `visit` gets each lethal one with the
// distances [m] from p to its square and to its centre, and returns false to stop.
template <class Visit>
void TerrainCostCritic::forEachLethalNear(const Eigen::Vector2d& p, const CriticContext& c,
                                          Visit&& visit) const {
  const double res = c.map.mapping.resolution();
  const Eigen::Vector2d rc = c.map.mapping.cellCoordinates(p);
  const Cell centre = c.map.mapping.cellOf(p);
  for (int r = centre.row - reach_; r <= centre.row + reach_; ++r) {
    for (int col = centre.col - reach_; col <= centre.col + reach_; ++col) {
      if (!c.map.contains({r, col}) || !(*c.map.lethal)(r, col)) continue;
      const double dr = std::abs(rc.x() - r), dc = std::abs(rc.y() - col);
      const double to_square = res * terp_common::distanceToCellSquare(dr, dc);
      if (!visit(to_square, res * std::hypot(dr, dc))) return;
    }
  }
}

bool TerrainCostCritic::covers(const Eigen::Vector2d& p, const CriticContext& c) const {
  bool covered = false;
  forEachLethalNear(p, c, [&](double to_square, double) {
    covered = to_square < c.robot_radius;
    return !covered;
  });
  return covered;
}

double TerrainCostCritic::lethalDistance(const Eigen::Vector2d& p, const CriticContext& c) const {
  double best = kInf;
  forEachLethalNear(p, c, [&](double, double to_centre) {
    best = std::min(best, to_centre);
    return true;
  });
  return best;
}

double TerrainCostCritic::score(const Trajectory& t, const CriticContext& c) const {
  if (t.poses.empty()) return 0.0;
  double sum = 0;
  for (const auto& pose : t.poses) {
    const Eigen::Vector2d p = pose.head<2>();
    const Cell centre = c.map.mapping.cellOf(p);
    if (!c.map.contains(centre)) return -1.0;
    if (covers(p, c) && !(startCovered() && lethalDistance(p, c) >= start_distance_)) {
      return -1.0;
    }
    sum += (*c.map.cost)(centre.row, centre.col) / 100.0;
  }
  return sum / static_cast<double>(t.poses.size());
}

}  // namespace terp_local_planner
