#pragma once

#include <vector>

#include "terp_local_planner/critics/trajectory_critic.h"

namespace terp_local_planner {

/// Mean cost-map value (C / 100) under the rollout's poses; infeasible if the robot's footprint
/// (a disc of robot_radius) at any pose covers a lethal cell, or a pose leaves the map. An
/// infeasible rollout counts with cost 1 (the most a cell can cost).
/// Where the footprint at the start already covers a lethal cell (a step the robot stands next
/// to, seen only now), a pose is infeasible only when a lethal cell comes nearer to it than to
/// the start: turning in place and driving away stay possible, driving closer does not.
class TerrainCostCritic : public TrajectoryCritic {
 public:
  using TrajectoryCritic::TrajectoryCritic;
  std::string name() const override { return "terrain_cost"; }
  /// The footprint's offsets [m] for the context's cell mapping and robot radius, and the
  /// start's clearance.
  void prepare(const CriticContext& c, const RobotState& start) override;
  double score(const Trajectory& t, const CriticContext& c) const override;
  double infeasibleCost() const override { return 1.0; }
  /// [m] a pose is infeasible when a lethal cell lies nearer to it than this: lethalDistance()
  /// of the start, infinity (no lethal cell under the footprint at all) when the start is clear.
  double allowedDistance() const { return allowed_; }
  /// [m] the distance from `p` to the nearest footprint offset on a lethal cell, or infinity
  /// when the footprint covers none.
  double lethalDistance(const Eigen::Vector2d& p, const CriticContext& c) const;

 private:
  std::vector<Eigen::Vector2d> footprint_;  ///< nearest first
  double allowed_ = 0;                      ///< [m] set by prepare()
};

}  // namespace terp_local_planner
