#include "terp_local_planner/critics/goal_distance_critic.h"

namespace terp_local_planner {

double GoalDistanceCritic::score(const Trajectory& t, const CriticContext& c) const {
  return (t.end() - c.waypoint).norm();
}

}  // namespace terp_local_planner
