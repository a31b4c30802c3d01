#include "terp_local_planner/rollout.h"

#include <cmath>

namespace terp_local_planner {

int rolloutSteps(double sim_time, double sim_dt) {
  return static_cast<int>(std::lround(sim_time / sim_dt));
}

Trajectory rollout(const RobotState& s, double v, double omega, const VelocityParams& p) {
  Trajectory t;
  t.v = v;
  t.omega = omega;
  const int steps = rolloutSteps(p.sim_time, p.sim_dt);
  t.poses.reserve(static_cast<std::size_t>(steps));
  double x = s.x, y = s.y, yaw = s.yaw;
  for (int k = 0; k < steps; ++k) {
    // Exact integration of a constant-curvature arc over one step.
    if (std::abs(omega) < 1e-9) {
      x += v * p.sim_dt * std::cos(yaw);
      y += v * p.sim_dt * std::sin(yaw);
    } else {
      const double next = yaw + omega * p.sim_dt;
      x += v / omega * (std::sin(next) - std::sin(yaw));
      y += v / omega * (std::cos(yaw) - std::cos(next));
      yaw = next;
    }
    t.poses.emplace_back(x, y, yaw);
  }
  return t;
}

}  // namespace terp_local_planner
