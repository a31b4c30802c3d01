#pragma once

#include <vector>

#include "terp_local_planner/critics/trajectory_critic.h"

namespace terp_local_planner {

/// Mean cost-map value (C / 100) under the rollout's poses; infeasible if the robot's footprint
/// (a disc of robot_radius) at any pose covers a lethal cell, or a pose leaves the map. An
/// infeasible rollout counts with cost 1 (the most a cell can cost).
class TerrainCostCritic : public TrajectoryCritic {
 public:
  using TrajectoryCritic::TrajectoryCritic;
  std::string name() const override { return "terrain_cost"; }
  /// The footprint's offsets [m] for the context's cell mapping and robot radius.
  void prepare(const CriticContext& c) override;
  double score(const Trajectory& t, const CriticContext& c) const override;
  double infeasibleCost() const override { return 1.0; }

 private:
  std::vector<Eigen::Vector2d> footprint_;
};

}  // namespace terp_local_planner
