#include "terp_local_planner/trajectory_scorer.h"

#include "terp_local_planner/critics/goal_distance_critic.h"
#include "terp_local_planner/critics/obstacle_critic.h"
#include "terp_local_planner/critics/path_distance_critic.h"
#include "terp_local_planner/critics/terrain_cost_critic.h"
#include "terp_local_planner/critics/tilt_critic.h"

namespace terp_local_planner {

std::vector<std::unique_ptr<TrajectoryCritic>> makeCritics(const VelocityParams& p) {
  std::vector<std::unique_ptr<TrajectoryCritic>> c;
  c.push_back(std::make_unique<GoalDistanceCritic>(p.goal_scale));
  c.push_back(std::make_unique<PathDistanceCritic>(p.path_scale));
  c.push_back(std::make_unique<TerrainCostCritic>(p.terrain_scale));
  c.push_back(std::make_unique<ObstacleCritic>(p.obstacle_scale));
  c.push_back(std::make_unique<TiltCritic>(p.tilt_scale, p));
  return c;
}

TrajectoryScorer::TrajectoryScorer(std::vector<std::unique_ptr<TrajectoryCritic>> critics)
    : critics_(std::move(critics)) {}

void TrajectoryScorer::prepare(const CriticContext& context, const RobotState& start) {
  for (const auto& critic : critics_) critic->prepare(context, start);
}

TrajectoryScore TrajectoryScorer::score(const Trajectory& t, const CriticContext& context) const {
  TrajectoryScore s;
  double obstacle = 0;
  for (const auto& critic : critics_) {
    const double raw = critic->score(t, context);
    s.feasible = s.feasible && raw >= 0;
    const double weighted = critic->scale() * (raw >= 0 ? raw : critic->infeasibleCost());
    (critic->column() == CostColumn::kGoal ? s.goal_cost : obstacle) += weighted;
  }
  s.total = s.goal_cost + obstacle;
  return s;
}

}  // namespace terp_local_planner
