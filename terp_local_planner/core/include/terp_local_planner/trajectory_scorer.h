// The velocity stage's list of weighted critics, and how their scores combine.
#pragma once

#include <memory>
#include <vector>

#include "terp_local_planner/critics/trajectory_critic.h"
#include "terp_local_planner/params.h"

namespace terp_local_planner {

/// One trajectory's scores as the stage and the DWA-RL observation use them.
struct TrajectoryScore {
  bool feasible = true;  ///< every critic scored >= 0
  /// Sum of scale x cost over the CostColumn::kGoal critics, in list order (an infeasible score
  /// counts as the critic's infeasibleCost()).
  double goal_cost = 0;
  /// goal_cost plus the same sum over the CostColumn::kObstacle critics: the classic DWA total
  /// (lower is better).
  double total = 0;
};

/// Call order per control period: prepare(), then score() for each trajectory.
class TrajectoryScorer {
 public:
  explicit TrajectoryScorer(std::vector<std::unique_ptr<TrajectoryCritic>> critics);
  void prepare(const CriticContext& context, const RobotState& start);
  TrajectoryScore score(const Trajectory& t, const CriticContext& context) const;
  const std::vector<std::unique_ptr<TrajectoryCritic>>& critics() const { return critics_; }

 private:
  std::vector<std::unique_ptr<TrajectoryCritic>> critics_;
};

/// The velocity stage's critics, weighted by `params` (the registry: a new critic is a new file
/// under critics/ plus one line in makeCritics()).
std::vector<std::unique_ptr<TrajectoryCritic>> makeCritics(const VelocityParams& params);

}  // namespace terp_local_planner
