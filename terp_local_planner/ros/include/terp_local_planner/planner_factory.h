// How the node and the nav_core plugin build the planner core: the velocity policy a
// `velocity_policy` parameter names, and the one shipped with the package.
#pragma once

#include <memory>
#include <string>

#include "terp_local_planner/local_planner.h"
#include "terp_local_planner/planner_ros_params.h"

namespace terp_local_planner {

/// The planner core for `params` with the velocity policy a `velocity_policy` parameter names:
/// the classic DWA choice for kClassicPolicy, else the TorchScript DWA-RL file, loaded for
/// `params`' window (throws ModelLoadError with the path; ParameterError for "").
std::unique_ptr<LocalPlanner> makeLocalPlanner(const PlannerParams& params,
                                               const std::string& velocity_policy);

/// The DWA-RL policy shipped with the package (models/dwa_rl_policy.pt of the 'terp' package
/// found by rospack): what the node and the plugin run when velocity_policy is not set. Throws
/// ParameterError when the package cannot be found.
std::string shippedPolicy();

}  // namespace terp_local_planner
