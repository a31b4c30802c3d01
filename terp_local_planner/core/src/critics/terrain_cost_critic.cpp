#include "terp_local_planner/critics/terrain_cost_critic.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace terp_local_planner {

void TerrainCostCritic::prepare(const CriticContext& c, const RobotState& start) {
  // Cell offsets of the robot's footprint, a disc of robot_radius around each pose, nearest
  // first (so lethalDistance() stops at the first lethal one).
  footprint_.clear();
  allowed_ = std::numeric_limits<double>::infinity();
  const double res = c.map.mapping.resolution();
  if (!(res > 0)) return;
  const int reach = static_cast<int>(std::ceil(c.robot_radius / res));
  for (int i = -reach; i <= reach; ++i) {
    for (int j = -reach; j <= reach; ++j) {
      const Eigen::Vector2d d = i * c.map.mapping.row_step + j * c.map.mapping.col_step;
      if (d.norm() <= c.robot_radius) footprint_.push_back(d);
    }
  }
  std::stable_sort(footprint_.begin(), footprint_.end(),
                   [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
                     return a.squaredNorm() < b.squaredNorm();
                   });
  if (c.map.cost == nullptr || c.map.lethal == nullptr) return;
  allowed_ = lethalDistance({start.x, start.y}, c);
}

double TerrainCostCritic::lethalDistance(const Eigen::Vector2d& p, const CriticContext& c) const {
  for (const Eigen::Vector2d& d : footprint_) {
    const Cell cell = c.map.mapping.cellOf(p + d);
    if (c.map.contains(cell) && (*c.map.lethal)(cell.row, cell.col)) return d.norm();
  }
  return std::numeric_limits<double>::infinity();
}

double TerrainCostCritic::score(const Trajectory& t, const CriticContext& c) const {
  if (t.poses.empty()) return 0.0;
  double sum = 0;
  for (const auto& pose : t.poses) {
    const Cell centre = c.map.mapping.cellOf(pose.head<2>());
    if (!c.map.contains(centre)) return -1.0;
    if (lethalDistance(pose.head<2>(), c) < allowed_) return -1.0;
    sum += (*c.map.cost)(centre.row, centre.col) / 100.0;
  }
  return sum / static_cast<double>(t.poses.size());
}

}  // namespace terp_local_planner
