// The TERP local planner: least-cost waypoint (Eq. 13-15) plus DWA-RL velocities, with
// re-planning and goal handling. What the nav_core adapter and the standalone node drive.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "terp_local_planner/velocity_stage.h"
#include "terp_local_planner/waypoint_selector.h"

namespace terp_local_planner {

enum class PlannerStatus {
  kMoving,            ///< a command towards the waypoint
  kGoalReached,       ///< within goal_tolerance: stop
  kNoGoal,            ///< setGoal() not called: stop
  kNoSafeWaypoint,    ///< no reachable arc cell: stop
  kNoFeasibleSample,  ///< every velocity sample is infeasible: stop
  kInvalidInput,      ///< see message: stop
};
const char* toString(PlannerStatus status);

struct PlannerOutput {
  PlannerStatus status = PlannerStatus::kInvalidInput;
  std::string message;
  double v = 0, omega = 0;   ///< [m/s, rad/s]; (0, 0) unless kMoving
  bool replanned = false;    ///< a new waypoint was chosen this cycle
  WaypointResult waypoint;   ///< the last waypoint selection (cells of the map it was made on)
  VelocityCommand velocity;  ///< this cycle's velocity stage (empty when stopped before it)
};

/// The goal g TERP steers by for a global plan (paper Sec. IV-D): starting from the plan point
/// nearest to `robot`, the first point where the plan leaves `map` (the local cost-map's
/// bounds), so that the goal lies beyond the window and the waypoint is chosen on the
/// exploration arc towards the plan's direction (Eq. 13-15); or the plan's last point, the final
/// goal, planned to directly, when the plan never leaves the map. All in the cost-map's frame
/// [m]. Returns nullopt for an empty plan.
std::optional<Eigen::Vector2d> planLocalGoal(const std::vector<Eigen::Vector2d>& plan,
                                             const Eigen::Vector2d& robot,
                                             const Eigen::AlignedBox2d& map);

/// Call order: construct, setGoal(), then computeVelocity() once per control period with the
/// newest cost-map. All positions are in one planar frame (odom), in which `map.mapping` places
/// the cost-map. Not thread-safe.
class LocalPlanner {
 public:
  /// Throws ParameterError for invalid params. A null policy means ClassicDwaPolicy.
  explicit LocalPlanner(const PlannerParams& params,
                        std::unique_ptr<VelocityPolicy> policy = nullptr);

  void setGoal(const Eigen::Vector2d& goal);
  void clearGoal();
  /// `map_version` changes whenever the cost-map does; a new version re-plans when it blocks the
  /// kept path (a lethal cell on it, or the path or waypoint off the map). Reaching the
  /// waypoint (waypoint_tolerance) or a new goal re-plans too.
  /// `obstacles`: obstacle point frames, newest first. Never throws for bad data.
  PlannerOutput computeVelocity(const CostMapView& map, long map_version, const RobotState& state,
                                const std::vector<std::vector<Eigen::Vector2d>>& obstacles = {});
  bool goalReached(const RobotState& state) const;
  /// The current waypoint and least-cost path [m], if any.
  const std::optional<Eigen::Vector2d>& waypoint() const { return waypoint_; }
  const std::vector<Eigen::Vector2d>& path() const { return path_; }
  const PlannerParams& params() const { return params_; }
  /// What chooses the velocities, e.g. "TorchScript '.../dwa_rl_policy.pt'" or "classic DWA
  /// (least total cost)" (VelocityPolicy::description()).
  std::string velocityStage() const { return stage_.policy().description(); }

 private:
  PlannerOutput stop(PlannerStatus status, const std::string& why);
  void resetPlan();

  PlannerParams params_;
  VelocityStage stage_;
  std::optional<Eigen::Vector2d> goal_;
  std::optional<Eigen::Vector2d> waypoint_;
  std::vector<Eigen::Vector2d> path_;
  WaypointResult last_selection_;
  long checked_version_ = 0;
  bool planned_ = false;
};

}  // namespace terp_local_planner
