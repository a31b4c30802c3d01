#include "terp_local_planner/critics/tilt_critic.h"

#include <algorithm>
#include <cmath>

namespace terp_local_planner {

TiltCritic::TiltCritic(double scale, const VelocityParams& p)
    : TrajectoryCritic(scale),
      wheels_{p.wheelbase, p.track},
      observed_only_(p.tilt_observed_only),
      base_roll_(p.rollLimit()),
      base_pitch_(p.pitchLimit()),
      roll_limit_(base_roll_),
      pitch_limit_(base_pitch_) {}

void TiltCritic::prepare(const CriticContext& c, const RobotState& start) {
  roll_limit_ = base_roll_;
  pitch_limit_ = base_pitch_;
  if (c.map.elevation == nullptr) return;
  const auto now = predictTilt(*c.map.elevation, c.map.mapping, {start.x, start.y, start.yaw},
                               wheels_, observed(c));
  if (!now) return;
  roll_limit_ = std::max(roll_limit_, std::abs(now->roll));
  pitch_limit_ = std::max(pitch_limit_, std::abs(now->pitch));
}

double TiltCritic::score(const Trajectory& t, const CriticContext& c) const {
  if (c.map.elevation == nullptr || t.poses.empty()) return 0.0;
  double sum = 0;
  for (const Eigen::Vector3d& pose : t.poses) {
    const auto tilt = predictTilt(*c.map.elevation, c.map.mapping, pose, wheels_, observed(c));
    if (!tilt) continue;
    const double ratio = tiltRatio(*tilt, roll_limit_, pitch_limit_);
    if (ratio > 1.0) return -1.0;
    sum += ratio * ratio;
  }
  return sum / static_cast<double>(t.poses.size());
}

}  // namespace terp_local_planner
