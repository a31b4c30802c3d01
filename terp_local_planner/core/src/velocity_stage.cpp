#include "terp_local_planner/velocity_stage.h"

#include <algorithm>
#include <exception>
#include <string>

namespace terp_local_planner {

namespace {

VelocityCommand stop(VelocityStatus status, const std::string& why) {
  VelocityCommand c;
  c.status = status;
  c.message = why;
  return c;
}

}  // namespace

const char* toString(VelocityStatus status) {
  switch (status) {
    case VelocityStatus::kOk:
      return "ok";
    case VelocityStatus::kPolicyFallback:
      return "policy_fallback";
    case VelocityStatus::kNoFeasibleSample:
      return "no_feasible_sample";
    case VelocityStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

bool drives(VelocityStatus status) {
  return status == VelocityStatus::kOk || status == VelocityStatus::kPolicyFallback;
}

VelocityStage::VelocityStage(const VelocityParams& params, std::unique_ptr<VelocityPolicy> policy)
    : params_(params),
      policy_(policy ? std::move(policy) : std::make_unique<ClassicDwaPolicy>()),
      scorer_(makeCritics(params)) {
  params_.validate();
}

TrajectoryScore VelocityStage::score(const RobotState& state, const CriticContext& context,
                                     double v, double omega) {
  scorer_.prepare(context, state);
  return scorer_.score(rollout(state, v, omega, params_), context);
}

VelocityCommand VelocityStage::compute(const RobotState& state, const CriticContext& context) {
  if (!state.isFinite())
    return stop(VelocityStatus::kInvalidInput, "the robot state is not finite");
  if (!context.waypoint.allFinite()) {
    return stop(VelocityStatus::kInvalidInput, "the waypoint is not finite");
  }
  const CostMapView& map = context.map;
  if (map.cost == nullptr || map.lethal == nullptr || map.cost->size() == 0 ||
      map.lethal->rows() != map.cost->rows() || map.lethal->cols() != map.cost->cols()) {
    return stop(VelocityStatus::kInvalidInput, "the cost-map is empty or its mask mismatched");
  }
  if (map.elevation != nullptr &&
      (map.elevation->rows() != map.cost->rows() || map.elevation->cols() != map.cost->cols())) {
    return stop(VelocityStatus::kInvalidInput,
                "the elevation grid and the cost-map differ in shape");
  }
  if (map.observed != nullptr &&
      (map.observed->rows() != map.cost->rows() || map.observed->cols() != map.cost->cols())) {
    return stop(VelocityStatus::kInvalidInput,
                "the observed mask and the cost-map differ in shape");
  }
  if (!map.contains(map.mapping.cellOf({state.x, state.y}))) {
    return stop(VelocityStatus::kInvalidInput, "the robot lies outside the cost-map");
  }

  // Generate and score.
  const auto samples = dynamicWindowSamples(state.v, state.omega, params_);
  const int n = static_cast<int>(samples.size());
  const MovingPoints moving = trackObstacles(context.obstacles, params_);
  VelocityParams ahead = params_;  // the rollouts of the prediction: prediction_time long
  ahead.sim_time = params_.prediction_time;
  scorer_.prepare(context, state);
  VelocityCommand cmd;
  cmd.trajectories.reserve(samples.size());
  std::vector<TrajectoryScore> scores(n);
  std::vector<std::vector<double>> obstacle_costs(n);
  std::vector<double> predicted(n, 0.0);  // 0: no obstacle point to predict
  for (int i = 0; i < n; ++i) {
    cmd.trajectories.push_back(rollout(state, samples[i].first, samples[i].second, params_));
    const Trajectory& t = cmd.trajectories.back();
    cmd.rollout_poses += t.poses.size();
    scores[i] = scorer_.score(t, context);
    obstacle_costs[i] =
        frameObstacleCosts(t, context.obstacles, params_.obstacle_frames, context.robot_radius);
    if (!moving.points.empty()) {  // without points the longer rollout is not needed
      const Trajectory longer = rollout(state, samples[i].first, samples[i].second, ahead);
      cmd.rollout_poses += longer.poses.size();
      const double clear =
          predictedClearance(longer, params_.sim_dt, moving, &cmd.pose_point_pairs);
      predicted[i] = proximity(obstacleCost(clear, context.robot_radius), context.robot_radius);
    }
  }
  cmd.observation = buildDwaRlObservation(samples, scores, obstacle_costs, predicted,
                                          params_.obstacle_frames, context.robot_radius);

  // Choose.
  const DwaRlObservation& o = cmd.observation;
  if (std::none_of(o.feasible.begin(), o.feasible.end(), [](char f) { return f != 0; })) {
    cmd.status = VelocityStatus::kNoFeasibleSample;
    cmd.message = "every sample of the dynamic window collides or enters lethal terrain";
    return cmd;
  }
  int chosen = -1;
  cmd.status = VelocityStatus::kOk;
  try {
    chosen = policy_->choose(o);
  } catch (const std::exception& e) {
    cmd.status = VelocityStatus::kPolicyFallback;
    cmd.message = std::string("the policy failed (") + e.what() + "); the classic choice was used";
  }
  const int row = executedRow(o.feasible, chosen);
  if (row != chosen && cmd.status == VelocityStatus::kOk) {
    cmd.status = VelocityStatus::kPolicyFallback;
    cmd.message = "the policy chose an infeasible row; the classic choice was used";
  }
  cmd.sample = o.order[row];
  cmd.v = samples[cmd.sample].first;
  cmd.omega = samples[cmd.sample].second;
  return cmd;
}

}  // namespace terp_local_planner
