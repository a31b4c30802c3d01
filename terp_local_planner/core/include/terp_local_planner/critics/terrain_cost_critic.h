#pragma once

#include <cmath>
#include <vector>

#include "terp_local_planner/critics/trajectory_critic.h"

namespace terp_local_planner {

/// Mean cost-map value (C / 100) under the rollout's poses; infeasible if the robot's footprint
/// (a disc of robot_radius) at any pose overlaps a lethal cell's square, or a pose leaves the
/// map. An infeasible rollout counts with cost 1 (the most a cell can cost).
/// Where the footprint at the start already overlaps a lethal cell (a step the robot stands next
/// to, seen only now), a pose is infeasible only when the nearest lethal cell centre comes
/// nearer to it than to the start: turning in place and driving away stay possible, driving
/// closer does not.
class TerrainCostCritic : public TrajectoryCritic {
 public:
  using TrajectoryCritic::TrajectoryCritic;
  std::string name() const override { return "terrain_cost"; }
  /// The search reach for the context's cell mapping and robot radius, and whether the start is
  /// clear.
  void prepare(const CriticContext& c, const RobotState& start) override;
  double score(const Trajectory& t, const CriticContext& c) const override;
  double infeasibleCost() const override { return 1.0; }
  /// Whether the footprint at the start overlaps a lethal cell (then the rule above holds).
  bool startCovered() const { return std::isfinite(start_distance_); }
  /// Whether the disc of robot_radius around `p` [m] overlaps a lethal cell's square.
  bool covers(const Eigen::Vector2d& p, const CriticContext& c) const;
  /// [m] the distance from `p` to the nearest lethal cell centre within robot_radius plus a cell
  /// of it, or infinity when there is none.
  double lethalDistance(const Eigen::Vector2d& p, const CriticContext& c) const;

 private:
  template <class Visit>
  void forEachLethalNear(const Eigen::Vector2d& p, const CriticContext& c, Visit&& visit) const;
  int reach_ = 0;              ///< [cells] searched around a pose's cell
  double start_distance_ = 0;  ///< [m] lethalDistance() of a covered start, else infinity
};

}  // namespace terp_local_planner
