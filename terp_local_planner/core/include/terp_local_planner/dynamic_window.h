// The dynamic window (Fox et al. 1997; DWA-RL's 12 x 12 samples): the (v, omega) commands
// reachable within one control period.
#pragma once

#include <utility>
#include <vector>

#include "terp_local_planner/params.h"

namespace terp_local_planner {

/// The window [v +- acc_v T] x [omega +- acc_omega T] around the current command (T =
/// control_period), clipped to the limits, sampled on a K_v x K_omega grid (v major): sample i
/// has v index i / K_omega and omega index i % K_omega. [m/s, rad/s]
std::vector<std::pair<double, double>> dynamicWindowSamples(double v, double omega,
                                                            const VelocityParams& params);

}  // namespace terp_local_planner
