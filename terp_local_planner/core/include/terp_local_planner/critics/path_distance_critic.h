#pragma once

#include "terp_local_planner/critics/trajectory_critic.h"

namespace terp_local_planner {

/// Distance [m] from the rollout's end to the nearest segment of the least-cost path (0 without
/// a path). Never infeasible.
class PathDistanceCritic : public TrajectoryCritic {
 public:
  using TrajectoryCritic::TrajectoryCritic;
  std::string name() const override { return "path_distance"; }
  double score(const Trajectory& t, const CriticContext& c) const override;
};

}  // namespace terp_local_planner
