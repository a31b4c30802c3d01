#pragma once

#include "terp_local_planner/critics/trajectory_critic.h"

namespace terp_local_planner {

/// Distance [m] from the rollout's end to the waypoint. Never infeasible.
class GoalDistanceCritic : public TrajectoryCritic {
 public:
  using TrajectoryCritic::TrajectoryCritic;
  std::string name() const override { return "goal_distance"; }
  double score(const Trajectory& t, const CriticContext& c) const override;
};

}  // namespace terp_local_planner
