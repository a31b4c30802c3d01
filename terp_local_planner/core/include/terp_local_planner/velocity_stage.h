// The DWA-RL velocity stage (paper Sec. IV-E; Patel et al., ICRA 2021), composed of parts it
// does not implement: the dynamic window and rollouts generate (v, omega) trajectories, the
// weighted critics score them, the obstacle tracker predicts moving obstacles, the DWA-RL
// observation is built from those scores, and a policy picks one feasible sample.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "terp_local_planner/critics/trajectory_critic.h"
#include "terp_local_planner/dwa_rl_observation.h"
#include "terp_local_planner/dynamic_window.h"
#include "terp_local_planner/obstacle_tracker.h"
#include "terp_local_planner/params.h"
#include "terp_local_planner/rollout.h"
#include "terp_local_planner/trajectory_scorer.h"
#include "terp_local_planner/velocity_policy.h"

namespace terp_local_planner {

enum class VelocityStatus {
  kOk,                ///< a feasible sample was chosen
  kPolicyFallback,    ///< the policy threw or chose an infeasible row: the classic choice drives
  kNoFeasibleSample,  ///< every sample collides or enters lethal terrain: stop
  kInvalidInput,      ///< see message: stop
};
/// Whether `status` comes with a command to drive (kOk or kPolicyFallback).
bool drives(VelocityStatus status);
const char* toString(VelocityStatus status);

struct VelocityCommand {
  VelocityStatus status = VelocityStatus::kInvalidInput;
  std::string message;
  double v = 0, omega = 0;  ///< [m/s, rad/s]; (0, 0) unless kOk
  int sample = -1;          ///< index of the chosen sample in dynamicWindowSamples(), -1 if none
  DwaRlObservation observation;
  std::vector<Trajectory> trajectories;  ///< per sample index
  /// The work done: rollout poses generated (the window's and the prediction's rollouts) and
  /// (pose, moving point) distances computed for the predicted clearance.
  std::size_t rollout_poses = 0;
  std::size_t pose_point_pairs = 0;
};

/// Call order: construct, then compute() once per control period. Not thread-safe.
class VelocityStage {
 public:
  /// Throws ParameterError for invalid params. A null policy means ClassicDwaPolicy.
  explicit VelocityStage(const VelocityParams& params,
                         std::unique_ptr<VelocityPolicy> policy = nullptr);
  /// Never throws for bad data: returns kInvalidInput with (0, 0). Nor for a policy that fails:
  /// an exception from VelocityPolicy::choose() (a TorchScript runtime error, say) or an
  /// infeasible row gives kPolicyFallback with the classic choice and the reason in `message`.
  VelocityCommand compute(const RobotState& state, const CriticContext& context);
  /// The rollout of (v, omega) from `state` scored by this stage's critics, as compute() would
  /// score a sample, for a command outside the dynamic window (the planner's back-off).
  TrajectoryScore score(const RobotState& state, const CriticContext& context, double v,
                        double omega);
  const VelocityParams& params() const { return params_; }
  const VelocityPolicy& policy() const { return *policy_; }
  const TrajectoryScorer& scorer() const { return scorer_; }

 private:
  VelocityParams params_;
  std::unique_ptr<VelocityPolicy> policy_;
  TrajectoryScorer scorer_;
};

}  // namespace terp_local_planner
