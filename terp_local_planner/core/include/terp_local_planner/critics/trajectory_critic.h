// The interface of the velocity stage's critics: each scores one aspect of a rolled-out
// trajectory, with a scale, and a negative score means infeasible.
#pragma once

#include <string>
#include <vector>

#include "terp_local_planner/cost_map_view.h"
#include "terp_local_planner/obstacle_tracker.h"
#include "terp_local_planner/trajectory.h"

namespace terp_local_planner {

/// What a critic sees besides the trajectory (core types only, so tests need no node).
struct CriticContext {
  CostMapView map;
  std::vector<Eigen::Vector2d> path;  ///< the least-cost path to the waypoint, [m]
  Eigen::Vector2d waypoint = Eigen::Vector2d::Zero();
  /// Obstacle frames, newest first, points [m] in the grid frame (see makeObstacleFrames()).
  std::vector<ObstacleFrame> obstacles;
  double robot_radius = 0.55;  ///< [m]
};

/// Which column of the DWA-RL observation a critic's cost belongs to (Patel et al. 2021 split
/// every sample's cost into an obstacle cost and a goal cost).
enum class CostColumn {
  kGoal,      ///< the goal cost: everything but obstacles (goal, path, terrain, ...)
  kObstacle,  ///< the obstacle cost (the observation holds it per frame)
};

/// Call order per control period: prepare() once with the period's context, then score() for
/// each trajectory with the same context. Implementations keep no state across periods.
class TrajectoryCritic {
 public:
  explicit TrajectoryCritic(double scale) : scale_(scale) {}
  virtual ~TrajectoryCritic() = default;
  /// Short snake_case name, as in logs and the docs.
  virtual std::string name() const = 0;
  /// Per-period preparation from the context and the robot's state at the rollouts' start (e.g.
  /// the footprint in cells). Default: nothing.
  virtual void prepare(const CriticContext& /*context*/, const RobotState& /*start*/) {}
  /// >= 0: the cost (lower is better); < 0: the trajectory is infeasible.
  virtual double score(const Trajectory& t, const CriticContext& context) const = 0;
  /// The cost an infeasible trajectory counts with in the totals (so that infeasible samples
  /// still rank among themselves in the observation).
  virtual double infeasibleCost() const { return 0.0; }
  virtual CostColumn column() const { return CostColumn::kGoal; }
  /// The weight of the cost in the total (a critic of scale 0 is still checked for feasibility).
  double scale() const { return scale_; }

 private:
  double scale_;
};

}  // namespace terp_local_planner
