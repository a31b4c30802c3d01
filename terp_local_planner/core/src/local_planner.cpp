#include "terp_local_planner/local_planner.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>
#include <vector>

#include "terp_local_planner/ground_hits.h"

namespace terp_local_planner {

const char* toString(PlannerStatus status) {
  switch (status) {
    case PlannerStatus::kMoving:
      return "moving";
    case PlannerStatus::kGoalReached:
      return "goal_reached";
    case PlannerStatus::kNoGoal:
      return "no_goal";
    case PlannerStatus::kNoSafeWaypoint:
      return "no_safe_waypoint";
    case PlannerStatus::kNoFeasibleSample:
      return "no_feasible_sample";
    case PlannerStatus::kInvalidInput:
      return "invalid_input";
    case PlannerStatus::kRecovering:
      return "recovering";
  }
  return "unknown";
}

bool drives(PlannerStatus status) {
  return status == PlannerStatus::kMoving || status == PlannerStatus::kRecovering;
}

LocalPlanner::LocalPlanner(const PlannerParams& params, std::unique_ptr<VelocityPolicy> policy)
    : params_(params), stage_(params.velocity, std::move(policy)) {
  params_.validate();
}

std::size_t nearestPlanPoint(const std::vector<Eigen::Vector2d>& plan,
                             const Eigen::Vector2d& robot) {
  std::size_t nearest = 0;
  for (std::size_t i = 1; i < plan.size(); ++i) {
    if ((plan[i] - robot).squaredNorm() < (plan[nearest] - robot).squaredNorm()) nearest = i;
  }
  return nearest;
}

namespace {

// planLocalGoal() with `inside(p)` saying whether p lies on the map.
template <class Inside>
std::optional<Eigen::Vector2d> localGoal(const std::vector<Eigen::Vector2d>& plan,
                                         const Eigen::Vector2d& robot, double lookahead,
                                         Inside inside) {
  if (plan.empty()) return std::nullopt;
  const std::size_t first = nearestPlanPoint(plan, robot);
  double along = 0;  // [m] along the plan from its point nearest the robot
  for (std::size_t i = first; i < plan.size(); ++i) {
    if (i > first) along += (plan[i] - plan[i - 1]).norm();
    if (!inside(plan[i]) || (lookahead > 0 && along >= lookahead)) return plan[i];
  }
  return plan.back();
}

}  // namespace

std::optional<Eigen::Vector2d> planLocalGoal(const std::vector<Eigen::Vector2d>& plan,
                                             const Eigen::Vector2d& robot,
                                             const Eigen::AlignedBox2d& map, double lookahead) {
  return localGoal(plan, robot, lookahead,
                   [&](const Eigen::Vector2d& p) { return map.contains(p); });
}

std::optional<Eigen::Vector2d> planLocalGoal(const std::vector<Eigen::Vector2d>& plan,
                                             const Eigen::Vector2d& robot, const CostMapView& map,
                                             double lookahead) {
  return localGoal(plan, robot, lookahead, [&](const Eigen::Vector2d& p) {
    return map.cost != nullptr && map.contains(map.mapping.cellOf(p));
  });
}

void LocalPlanner::setGoal(const Eigen::Vector2d& goal) {
  plan_.clear();
  goal_ = goal;
  resetPlan();
}

void LocalPlanner::setPlan(std::vector<Eigen::Vector2d> plan) {
  if (plan.empty()) {
    clearGoal();
    return;
  }
  if (plan_.empty() || (plan.back() - plan_.back()).norm() > params_.planner.goal_tolerance) {
    clearGoal();
  }
  plan_ = std::move(plan);
}

void LocalPlanner::followPlan(const CostMapView& map, const RobotState& state) {
  const auto local = planLocalGoal(plan_, {state.x, state.y}, map, params_.route.plan_lookahead);
  const bool end = isPlanEnd(*local);
  if (!goal_ || (*local - *goal_).norm() > (end ? 1e-9 : params_.route.local_goal_step)) {
    goal_ = *local;
    resetPlan();
  }
}

bool LocalPlanner::isPlanEnd(const Eigen::Vector2d& p) const {
  return !plan_.empty() && (p - plan_.back()).norm() < 1e-9;
}

Eigen::Vector2d LocalPlanner::steeringGoal(const CostMapView& map, const Cell& robot) const {
  const Eigen::Vector2d goal = map.mapping.cellCoordinates(*goal_);
  const bool end = plan_.empty() || isPlanEnd(*goal_);
  if (end || !map.contains(map.mapping.cellOf(*goal_))) return goal;
  const Eigen::Vector2d from(robot.row, robot.col);
  const Eigen::Vector2d towards = goal - from;
  if (!(towards.norm() > 1e-9)) return goal;
  const double beyond = static_cast<double>(map.cost->rows() + map.cost->cols());  // [cells]
  return from + towards.normalized() * beyond;
}

void LocalPlanner::clearGoal() {
  plan_.clear();
  goal_.reset();
  resetPlan();
  history_.clear();
  backoff_from_.reset();
  traps_.clear();
}

void LocalPlanner::resetPlan() {
  waypoint_.reset();
  path_.clear();
  planned_ = false;
}

bool LocalPlanner::goalReached(const RobotState& state) const {
  const std::optional<Eigen::Vector2d> end =
      plan_.empty() ? goal_ : std::optional<Eigen::Vector2d>(plan_.back());
  return end && (Eigen::Vector2d(state.x, state.y) - *end).norm() <= params_.planner.goal_tolerance;
}

bool LocalPlanner::noProgress(const Eigen::Vector2d& here) {
  const LocalPlannerParams& p = params_.planner;
  if (!(p.recovery_progress > 0)) return false;
  const auto window =
      static_cast<std::size_t>(std::ceil(p.recovery_window / params_.velocity.control_period));
  history_.push_back(here);
  while (history_.size() > window + 1) history_.pop_front();
  if (history_.size() <= window) return false;
  for (const Eigen::Vector2d& past : history_) {
    if ((past - here).norm() >= p.recovery_progress) return false;
  }
  return true;
}

std::optional<PlannerOutput> LocalPlanner::backOff(const RobotState& state,
                                                   const CriticContext& context) {
  const LocalPlannerParams& p = params_.planner;
  const Eigen::Vector2d here(state.x, state.y);
  if (!backoff_from_ || (here - *backoff_from_).norm() >= p.backoff_distance ||
      !stage_.score(state, context, -p.backoff_speed, 0.0).feasible) {
    backoff_from_.reset();
    history_.clear();
    return std::nullopt;
  }
  PlannerOutput out;
  out.status = PlannerStatus::kRecovering;
  out.message = "no progress: backing off";
  out.v = -p.backoff_speed;
  out.waypoint = last_selection_;
  return out;
}

namespace {

// Whether every pose of `t` lies on a cell the cost-map's sensors observed (true without the
// observed mask: then every cell counts as observed).
bool onObservedGround(const Trajectory& t, const CostMapView& map) {
  if (map.observed == nullptr) return true;
  for (const auto& pose : t.poses) {
    const Cell c = map.mapping.cellOf(pose.head<2>());
    if (!map.contains(c) || (*map.observed)(c.row, c.col) == 0) return false;
  }
  return true;
}

}  // namespace

std::optional<PlannerOutput> LocalPlanner::yieldTo(const RobotState& state,
                                                   const CriticContext& context,
                                                   PlannerStatus cornered) {
  const LocalPlannerParams& p = params_.planner;
  const VelocityParams& vp = params_.velocity;
  if (!(p.yield_clearance > 0) || context.obstacles.empty()) return std::nullopt;
  const MovingPoints moving = trackObstacles(context.obstacles, vp);
  if (moving.points.empty()) return std::nullopt;
  VelocityParams ahead = vp;
  ahead.sim_time = vp.prediction_time;
  const auto clearanceOf = [&](double v, double omega) {
    const Trajectory t = rollout(state, v, omega, ahead);
    yield_poses_ += t.poses.size();
    return predictedClearance(t, vp.sim_dt, moving, &yield_pairs_);
  };
  const double standing = clearanceOf(0.0, 0.0);
  if (standing >= p.yield_clearance) return std::nullopt;  // its path misses the robot
  // The terrain decides where the robot may go; the obstacles' newest frame would rule out
  // every rollout here (that is why nothing was feasible), so only the prediction judges them.
  CriticContext terrain = context;
  terrain.obstacles.clear();
  // Backwards at backoff_speed and forwards at max_v, the way it went last period first: while
  // that way still beats standing it is kept (switching every period, the robot went nowhere).
  std::vector<double> ways = {-p.backoff_speed, vp.max_v};
  if (last_yield_ > 0) std::swap(ways[0], ways[1]);
  double best_clearance = standing;
  std::optional<std::pair<double, double>> best;
  for (const double v : ways) {
    if (best && last_yield_ != 0) break;
    for (const double share : {0.0, -0.5, 0.5, -1.0, 1.0}) {
      const double omega = share * vp.max_omega;
      if (!stage_.score(state, terrain, v, omega).feasible) continue;
      if (!onObservedGround(rollout(state, v, omega, vp), context.map)) continue;
      const double clearance = clearanceOf(v, omega);
      if (clearance > best_clearance) {
        best_clearance = clearance;
        best = std::make_pair(v, omega);
      }
    }
  }
  std::ostringstream why;
  why.precision(2);
  why << std::fixed << "yielding: an obstacle is predicted " << standing
      << " m from the standing robot; ";
  PlannerOutput out;
  out.waypoint = last_selection_;
  if (!best) {
    why << "no way out (backwards or forwards, on observed traversable ground) keeps it "
           "farther: stopped";
    out.status = cornered;
    out.message = why.str();
    return out;
  }
  yielded_ = best->first < 0 ? -1 : 1;
  why << (best->first < 0 ? "backing" : "driving") << " out of its way (" << best_clearance
      << " m)";
  out.status = PlannerStatus::kRecovering;
  out.message = why.str();
  std::tie(out.v, out.omega) = *best;
  return out;
}

Grid LocalPlanner::costWithTraps(const CostMapView& map) const {
  Grid cost = *map.cost;
  const LocalPlannerParams& p = params_.planner;
  for (int r = 0; r < cost.rows(); ++r) {
    for (int c = 0; c < cost.cols(); ++c) {
      const Eigen::Vector2d centre = map.mapping.centreOf({r, c});
      for (const Eigen::Vector2d& trap : traps_) {
        if ((centre - trap).norm() <= p.trap_radius) {
          cost(r, c) += static_cast<float>(p.trap_cost);
          break;
        }
      }
    }
  }
  return cost;
}

PlannerOutput LocalPlanner::stop(PlannerStatus status, const std::string& why) {
  PlannerOutput out;
  out.status = status;
  out.message = why;
  out.waypoint = last_selection_;
  return out;
}

namespace {

bool pathBlocked(const CostMapView& map, const std::vector<Eigen::Vector2d>& path,
                 const std::optional<Eigen::Vector2d>& waypoint) {
  if (!waypoint) return true;
  for (const Eigen::Vector2d& p : path) {
    const Cell c = map.mapping.cellOf(p);
    if (!map.contains(c) || (*map.lethal)(c.row, c.col)) return true;
  }
  return !map.contains(map.mapping.cellOf(*waypoint));
}

}  // namespace

std::pair<double, double> commandWithinLimits(double v, double omega, const PlannerParams& limits) {
  if (!std::isfinite(v) || !std::isfinite(omega)) return {0.0, 0.0};
  const VelocityParams& l = limits.velocity;
  return {std::clamp(v, std::min({l.min_v, 0.0, -limits.planner.backoff_speed}), l.max_v),
          std::clamp(omega, -l.max_omega, l.max_omega)};
}

PlannerOutput LocalPlanner::computeVelocity(
    const CostMapView& map, long map_version, const RobotState& state,
    const std::vector<std::vector<Eigen::Vector2d>>& obstacles) {
  settled_this_cycle_ = 0;
  yield_poses_ = yield_pairs_ = 0;
  last_yield_ = yielded_;
  yielded_ = 0;
  std::size_t ground_hits = 0;
  if (!plan_.empty() && state.isFinite()) followPlan(map, state);
  PlannerOutput out =
      plan(map, map_version, state,
           dropGroundHits(obstacles, {state.x, state.y}, map, params_.velocity, &ground_hits));
  std::tie(out.v, out.omega) = commandWithinLimits(out.v, out.omega, params_);
  out.cells_settled = settled_this_cycle_;
  out.velocity.rollout_poses += yield_poses_;  // yielding's predictions count too
  out.velocity.pose_point_pairs += yield_pairs_;
  out.ground_hits = ground_hits;
  return out;
}

PlannerOutput LocalPlanner::plan(const CostMapView& map, long map_version, const RobotState& state,
                                 const std::vector<std::vector<Eigen::Vector2d>>& obstacles) {
  if (!goal_) return stop(PlannerStatus::kNoGoal, "no goal set");
  if (!state.isFinite() || !goal_->allFinite()) {
    return stop(PlannerStatus::kInvalidInput, "the robot state or the goal is not finite");
  }
  if (goalReached(state)) {
    history_.clear();
    return stop(PlannerStatus::kGoalReached, "");
  }
  if (map.cost == nullptr || map.lethal == nullptr || map.cost->size() == 0) {
    return stop(PlannerStatus::kInvalidInput, "no cost-map");
  }
  const Eigen::Vector2d here(state.x, state.y);
  CriticContext context;
  context.map = map;
  context.obstacles = makeObstacleFrames(obstacles, here);
  context.robot_radius = params_.velocity.robot_radius;
  context.waypoint = here;  // the back-off is judged by feasibility only
  if (backoff_from_) {
    if (auto out = backOff(state, context)) return *out;
    resetPlan();  // the back-off ended: a new plan, round the spot
  } else if (noProgress(here)) {
    traps_.push_back(here);
    if (static_cast<int>(traps_.size()) > params_.planner.max_traps) traps_.erase(traps_.begin());
    backoff_from_ = here;
    resetPlan();
    if (auto out = backOff(state, context)) return *out;
  }
  const bool near_waypoint =
      waypoint_ && (here - *waypoint_).norm() <= params_.planner.waypoint_tolerance;
  // A new map re-plans only when it blocks the kept path (a lethal cell on it, or the path
  // leaving the map): re-planning on every map made the waypoint flip between near-equal
  // candidates as the heading-aligned grid turned with the robot, and it rotated in place.
  const bool blocked =
      planned_ && map_version != checked_version_ && pathBlocked(map, path_, waypoint_);
  checked_version_ = map_version;  // the map the plan was last checked against
  bool replanned = false;
  if (!planned_ || blocked || near_waypoint) {
    const Cell robot = map.mapping.cellOf(here);
    const Grid trapped = traps_.empty() ? Grid() : costWithTraps(map);
    const PathTilt tilt =
        pathTilt(map, params_.velocity.tilt_observed_only ? map.observed : nullptr, params_);
    last_selection_ = selectWaypoint(traps_.empty() ? *map.cost : trapped, *map.lethal,
                                     map.mapping.row_step.norm(), robot, steeringGoal(map, robot),
                                     params_.waypoint, map.elevation ? &tilt : nullptr);
    settled_this_cycle_ = last_selection_.cells_settled;
    planned_ = true;
    replanned = true;
    waypoint_.reset();
    path_.clear();
    if (!last_selection_.ok()) {
      if (last_selection_.status == WaypointStatus::kInvalidInput) {
        return stop(PlannerStatus::kInvalidInput, last_selection_.message);
      }
      // An obstacle beside the robot can close every way out in the cost-map too.
      if (auto yielding = yieldTo(state, context, PlannerStatus::kNoSafeWaypoint)) {
        yielding->replanned = true;
        return *yielding;
      }
      return stop(PlannerStatus::kNoSafeWaypoint, last_selection_.message);
    }
    waypoint_ = map.mapping.centreOf(last_selection_.waypoint);
    for (const Cell& c : last_selection_.path) path_.push_back(map.mapping.centreOf(c));
    if (last_selection_.status == WaypointStatus::kGoal) waypoint_ = *goal_;
  }
  if (last_selection_.status == WaypointStatus::kNearestToGoal &&
      (here - *waypoint_).norm() <= params_.planner.waypoint_tolerance) {
    // As near as it gets: stand, and do not count it as a lack of progress to recover from.
    history_.clear();
    std::ostringstream why;
    why.precision(2);
    why << std::fixed << "the goal lies in a lethal cell; stopped at the nearest reachable cell, "
        << (here - *goal_).norm() << " m from it";
    return stop(PlannerStatus::kNoSafeWaypoint, why.str());
  }
  if (!waypoint_) {
    if (auto yielding = yieldTo(state, context, PlannerStatus::kNoSafeWaypoint)) return *yielding;
    return stop(PlannerStatus::kNoSafeWaypoint, last_selection_.message);
  }

  context.path = path_;
  context.waypoint = *waypoint_;
  PlannerOutput out;
  out.replanned = replanned;
  out.waypoint = last_selection_;
  out.velocity = stage_.compute(state, context);
  out.message = out.velocity.message;
  switch (out.velocity.status) {
    case VelocityStatus::kOk:
    case VelocityStatus::kPolicyFallback:  // moving on the classic choice; message says why
      // Turning in place, the robot stands in an obstacle's way as much as standing does.
      if (std::abs(out.velocity.v) < params_.planner.yield_speed) {
        auto yielding = yieldTo(state, context, PlannerStatus::kMoving);
        if (yielding && yielding->status == PlannerStatus::kRecovering) {
          yielding->replanned = replanned;
          yielding->velocity = std::move(out.velocity);
          return *yielding;
        }
      }
      out.status = PlannerStatus::kMoving;
      out.v = out.velocity.v;
      out.omega = out.velocity.omega;
      break;
    case VelocityStatus::kNoFeasibleSample:
      if (auto yielding = yieldTo(state, context, PlannerStatus::kNoFeasibleSample)) {
        yielding->replanned = replanned;
        yielding->velocity = std::move(out.velocity);
        return *yielding;
      }
      out.status = PlannerStatus::kNoFeasibleSample;
      break;
    case VelocityStatus::kInvalidInput:
      out.status = PlannerStatus::kInvalidInput;
      break;
  }
  return out;
}

}  // namespace terp_local_planner
