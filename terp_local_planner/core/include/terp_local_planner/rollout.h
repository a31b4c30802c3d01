// The forward model of the velocity stage: a constant (v, omega) command integrated exactly.
#pragma once

#include "terp_local_planner/params.h"
#include "terp_local_planner/trajectory.h"

namespace terp_local_planner {

/// Unicycle rollout of a constant (v, omega) [m/s, rad/s] from `state` for params.sim_time at
/// params.sim_dt (exact constant-curvature arcs).
Trajectory rollout(const RobotState& state, double v, double omega, const VelocityParams& params);

}  // namespace terp_local_planner
