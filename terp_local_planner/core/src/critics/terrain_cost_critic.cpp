#include "terp_local_planner/critics/terrain_cost_critic.h"

#include <cmath>

namespace terp_local_planner {

void TerrainCostCritic::prepare(const CriticContext& c) {
  // Cell offsets of the robot's footprint, a disc of robot_radius around each pose.
  footprint_.clear();
  const double res = c.map.mapping.resolution();
  if (!(res > 0)) return;
  const int reach = static_cast<int>(std::ceil(c.robot_radius / res));
  for (int i = -reach; i <= reach; ++i) {
    for (int j = -reach; j <= reach; ++j) {
      const Eigen::Vector2d d = i * c.map.mapping.row_step + j * c.map.mapping.col_step;
      if (d.norm() <= c.robot_radius) footprint_.push_back(d);
    }
  }
}

double TerrainCostCritic::score(const Trajectory& t, const CriticContext& c) const {
  if (t.poses.empty()) return 0.0;
  double sum = 0;
  for (const auto& pose : t.poses) {
    const Cell centre = c.map.mapping.cellOf(pose.head<2>());
    if (!c.map.contains(centre)) return -1.0;
    for (const Eigen::Vector2d& d : footprint_) {
      const Cell cell = c.map.mapping.cellOf(pose.head<2>() + d);
      if (c.map.contains(cell) && (*c.map.lethal)(cell.row, cell.col)) return -1.0;
    }
    sum += (*c.map.cost)(centre.row, centre.col) / 100.0;
  }
  return sum / static_cast<double>(t.poses.size());
}

}  // namespace terp_local_planner
