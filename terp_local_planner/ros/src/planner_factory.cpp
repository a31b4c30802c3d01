#include "terp_local_planner/planner_factory.h"

#include "terp_common/ros_params.h"  // shippedModelFile

namespace terp_local_planner {

std::string shippedPolicy() {
  return terp_common::shippedModelFile("dwa_rl_policy.pt",
                                       "velocity_policy (a TorchScript file, or 'classic')");
}

std::unique_ptr<LocalPlanner> makeLocalPlanner(const PlannerParams& params,
                                               const std::string& velocity_policy) {
  if (velocity_policy.empty()) {
    throw ParameterError(
        "parameter 'velocity_policy' is empty: name a DWA-RL TorchScript file, or 'classic' for "
        "the classic DWA choice");
  }
  std::unique_ptr<VelocityPolicy> policy;
  if (velocity_policy != kClassicPolicy) {
    policy = loadTorchScriptPolicy(velocity_policy, params.velocity.numSamples(),
                                   params.velocity.obstacle_frames);
  }
  return std::make_unique<LocalPlanner>(params, std::move(policy));
}

}  // namespace terp_local_planner
