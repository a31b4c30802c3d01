// The forward model of the velocity stage: a constant (v, omega) command integrated exactly.
#pragma once

#include "terp_local_planner/params.h"
#include "terp_local_planner/trajectory.h"

namespace terp_local_planner {

/// The poses of a rollout `sim_time` [s] long at `sim_dt` [s]: the nearest whole number of steps.
int rolloutSteps(double sim_time, double sim_dt);

/// Unicycle rollout of a constant (v, omega) [m/s, rad/s] from `state` for params.sim_time at
/// params.sim_dt (exact constant-curvature arcs): rolloutSteps() poses, sim_dt apart.
Trajectory rollout(const RobotState& state, double v, double omega, const VelocityParams& params);

}  // namespace terp_local_planner
