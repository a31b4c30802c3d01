#include "terp_local_planner/critics/obstacle_critic.h"

namespace terp_local_planner {

double ObstacleCritic::score(const Trajectory& t, const CriticContext& c) const {
  if (c.obstacles.empty()) return 0.0;
  const double clear = c.obstacles.front().clearance(t);
  return clear < c.robot_radius ? -1.0 : obstacleCost(clear, c.robot_radius);
}

}  // namespace terp_local_planner
