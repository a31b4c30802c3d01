#pragma once

#include "terp_local_planner/critics/trajectory_critic.h"

namespace terp_local_planner {

/// obstacleCost() of the clearance to the newest obstacle frame: 1 / clearance [1/m], 0 without
/// obstacles; infeasible if a pose comes closer than robot_radius to a point, counting then with
/// kCollisionCost.
class ObstacleCritic : public TrajectoryCritic {
 public:
  using TrajectoryCritic::TrajectoryCritic;
  std::string name() const override { return "obstacle"; }
  double score(const Trajectory& t, const CriticContext& c) const override;
  double infeasibleCost() const override { return kCollisionCost; }
  CostColumn column() const override { return CostColumn::kObstacle; }
};

}  // namespace terp_local_planner
