// The TERP local planner: least-cost waypoint (Eq. 13-15) plus DWA-RL velocities, with
// re-planning and goal handling. What the nav_core adapter and the standalone node drive.
#pragma once

#include <Eigen/Geometry>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <utility>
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
  kRecovering,        ///< backing off: no progress, or yielding to an obstacle (LocalPlanner)
};
const char* toString(PlannerStatus status);
/// Whether `status` comes with a command to drive (kMoving or kRecovering).
bool drives(PlannerStatus status);

struct PlannerOutput {
  PlannerStatus status = PlannerStatus::kInvalidInput;
  std::string message;
  double v = 0, omega = 0;        ///< [m/s, rad/s]; (0, 0) unless drives(status)
  bool replanned = false;         ///< a new waypoint was chosen this cycle
  WaypointResult waypoint;        ///< the last waypoint selection (cells of the map it was made on)
  VelocityCommand velocity;       ///< this cycle's velocity stage (empty when stopped before it)
  std::size_t cells_settled = 0;  ///< cells this cycle's Dijkstra search settled (0: no search)
  std::size_t ground_hits = 0;    ///< obstacle points the ground explained, dropped (ground_hits.h)
  /// The cycle's work in elementary steps, whatever the machine: Dijkstra cells settled, rollout
  /// poses generated and (pose, moving point) distances computed. A soak bounds it.
  std::size_t work() const {
    return cells_settled + velocity.rollout_poses + velocity.pose_point_pairs;
  }
};

/// The goal g TERP steers by for a global plan (paper Sec. IV-D): starting from the plan point
/// nearest to `robot`, the first point where the plan leaves `map` (the local cost-map's
/// bounds), so that the waypoint is chosen on the exploration arc towards the plan's direction
/// (Eq. 13-15); or the plan's last point, the final goal, when the plan never leaves the map.
/// With `lookahead` > 0 [m] (beyond the paper), the first point at least that far along the
/// plan from the nearest one, if it comes before the map's edge, so that the robot keeps to a
/// plan that bends round a hazard inside the window instead of heading for where the plan
/// leaves it (LocalPlanner steers the arc by its direction). All in the cost-map's frame [m].
/// Returns nullopt for an empty plan.
std::optional<Eigen::Vector2d> planLocalGoal(const std::vector<Eigen::Vector2d>& plan,
                                             const Eigen::Vector2d& robot,
                                             const Eigen::AlignedBox2d& map, double lookahead = 0);
/// The index of the plan point nearest to `robot` (the first of equals); 0 for an empty plan.
/// planLocalGoal() and routeBlocked() look ahead of the robot from there.
std::size_t nearestPlanPoint(const std::vector<Eigen::Vector2d>& plan,
                             const Eigen::Vector2d& robot);
/// The same, the plan leaving the cells of `map` (whatever their orientation).
std::optional<Eigen::Vector2d> planLocalGoal(const std::vector<Eigen::Vector2d>& plan,
                                             const Eigen::Vector2d& robot, const CostMapView& map,
                                             double lookahead = 0);

/// (v, omega) [m/s, rad/s] within what a robot may be commanded: v in [min(min_v, 0,
/// -backoff_speed), max_v], |omega| <= max_omega; (0, 0) when either is not finite. Every
/// command of computeVelocity() passes through it, so a sample's last-bit overshoot
/// (0.4000000000000001 rad/s) never reaches the simulator while the ROS adapters send 0.4.
std::pair<double, double> commandWithinLimits(double v, double omega, const PlannerParams& limits);

/// Call order: construct, setGoal(), then computeVelocity() once per control period with the
/// newest cost-map. All positions are in one planar frame (odom), in which `map.mapping` places
/// the cost-map. Not thread-safe.
///
/// Recovery (beyond the paper, whose planner stops when nothing is safe): when the robot moved
/// less than recovery_progress within the last recovery_window (counted in control periods),
/// whatever the reason (no feasible sample, no safe waypoint, a policy that turns on the spot),
/// it backs off straight back at backoff_speed for backoff_distance while that rollout is
/// feasible for the velocity stage's critics, remembers the spot, and re-plans with the cost
/// within trap_radius of each remembered spot raised by trap_cost, so the next path goes round.
///
/// Yielding (beyond the paper): when no sample is feasible or no waypoint is reachable (an
/// obstacle beside the robot closes the cost-map round it too), and the obstacle frames show an
/// obstacle that, moving as they show, comes within yield_clearance of the standing robot within
/// prediction_time, the robot moves out of its way instead of standing there. The way out: of
/// the arcs backwards at backoff_speed and forwards at max_v (omega 0, -max_omega / 2,
/// max_omega / 2, -max_omega, max_omega) whose rollouts stay on traversable terrain (the
/// velocity stage's critics, the obstacles left to the prediction) and on observed ground, the
/// one that keeps the largest predicted clearance, if that is larger than standing's; the way
/// (backwards or forwards) of the last period is kept while it still is. Status kRecovering.
/// With no way out it stops and says so (the message). Re-judged every control period.
class LocalPlanner {
 public:
  /// Throws ParameterError for invalid params. A null policy means ClassicDwaPolicy.
  explicit LocalPlanner(const PlannerParams& params,
                        std::unique_ptr<VelocityPolicy> policy = nullptr);

  /// A new goal re-plans; the remembered spots are kept (setPlan() moves the goal along a
  /// plan), clearGoal() forgets them. A goal drops the plan setPlan() gave.
  void setGoal(const Eigen::Vector2d& goal);
  void clearGoal();
  /// Follows `plan` [m, the cost-map's frame]: a global plan, or a route (route.h). Each
  /// computeVelocity() takes planLocalGoal() of it over the map it is given (plan_lookahead),
  /// and steers by it when it lies more than local_goal_step from the goal in use, or is the
  /// plan's end (a goal inside the map but not the end, by its direction: steeringGoal()); at an
  /// intermediate goal it heads for the next one instead of stopping, and only the plan's end
  /// is reached. A plan ending more than goal_tolerance from the last plan's end is a new goal:
  /// the progress history and the remembered spots are forgotten (clearGoal()); a plan sent
  /// again (move_base re-plans every second) keeps them, as the back-off needs. An empty plan
  /// is clearGoal().
  void setPlan(std::vector<Eigen::Vector2d> plan);
  const std::vector<Eigen::Vector2d>& plan() const { return plan_; }
  /// `map_version` changes whenever the cost-map does; a new version re-plans when it blocks the
  /// kept path (a lethal cell on it, or the path or waypoint off the map). Reaching the
  /// waypoint (waypoint_tolerance) or a new goal re-plans too.
  /// `obstacles`: obstacle point frames, newest first. Never throws for bad data; the command is
  /// within the limits (commandWithinLimits()).
  PlannerOutput computeVelocity(const CostMapView& map, long map_version, const RobotState& state,
                                const std::vector<std::vector<Eigen::Vector2d>>& obstacles = {});
  /// Within goal_tolerance of the goal, or of the plan's end when following a plan.
  bool goalReached(const RobotState& state) const;
  /// The current waypoint and least-cost path [m], if any.
  const std::optional<Eigen::Vector2d>& waypoint() const { return waypoint_; }
  const std::vector<Eigen::Vector2d>& path() const { return path_; }
  const PlannerParams& params() const { return params_; }
  /// The spots recovered from [m], oldest first.
  const std::vector<Eigen::Vector2d>& traps() const { return traps_; }
  /// What chooses the velocities, e.g. "TorchScript '.../dwa_rl_policy.pt'" or "classic DWA
  /// (least total cost)" (VelocityPolicy::description()).
  std::string velocityStage() const { return stage_.policy().description(); }

 private:
  /// computeVelocity() less its work count (PlannerOutput::cells_settled).
  PlannerOutput plan(const CostMapView& map, long map_version, const RobotState& state,
                     const std::vector<std::vector<Eigen::Vector2d>>& obstacles);
  /// Moves goal_ along plan_ (setPlan()) over `map`.
  void followPlan(const CostMapView& map, const RobotState& state);
  /// Whether `p` is plan_'s last point (false without a plan).
  bool isPlanEnd(const Eigen::Vector2d& p) const;
  /// The goal the waypoint search steers by, in `map`'s cell coordinates: goal_; or, for a
  /// point of a plan inside the map that is not the plan's end (plan_lookahead), a point in its
  /// direction from `robot` beyond the map, so that the waypoint is still chosen on the
  /// exploration arc (Eq. 13-15), towards where the plan goes next.
  Eigen::Vector2d steeringGoal(const CostMapView& map, const Cell& robot) const;
  PlannerOutput stop(PlannerStatus status, const std::string& why);
  void resetPlan();
  /// Records `here`; true when the robot made no progress over the recovery window.
  bool noProgress(const Eigen::Vector2d& here);
  /// The back-off command while it lasts and is feasible; nullopt when it ends.
  std::optional<PlannerOutput> backOff(const RobotState& state, const CriticContext& context);
  /// The yielding command (see the class comment); a stop with status `cornered` that says so
  /// when no way out keeps more clearance than standing; nullopt when no obstacle is predicted
  /// within yield_clearance of the standing robot.
  std::optional<PlannerOutput> yieldTo(const RobotState& state, const CriticContext& context,
                                       PlannerStatus cornered);
  /// `cost` with trap_cost added within trap_radius of each remembered spot.
  Grid costWithTraps(const CostMapView& map) const;

  PlannerParams params_;
  VelocityStage stage_;
  std::optional<Eigen::Vector2d> goal_;
  std::vector<Eigen::Vector2d> plan_;  ///< setPlan()'s; empty: steer by goal_ alone
  std::optional<Eigen::Vector2d> waypoint_;
  std::vector<Eigen::Vector2d> path_;
  WaypointResult last_selection_;
  std::size_t settled_this_cycle_ = 0;  ///< cells_settled of the cycle in progress
  std::size_t yield_poses_ = 0;         ///< yieldTo()'s prediction rollout poses this cycle ...
  std::size_t yield_pairs_ = 0;         ///< ... and its (pose, disc) comparisons
  int yielded_ = 0;                     ///< this cycle's yielding: -1 backwards, 1 forwards, 0 none
  int last_yield_ = 0;                  ///< the last cycle's
  long checked_version_ = 0;
  bool planned_ = false;
  std::deque<Eigen::Vector2d> history_;  ///< the robot's positions, one per cycle, newest last
  std::optional<Eigen::Vector2d> backoff_from_;  ///< where the current back-off started
  std::vector<Eigen::Vector2d> traps_;
};

}  // namespace terp_local_planner
