#include "terp_local_planner/params.h"

#include <algorithm>
#include <string>

namespace terp_local_planner {

void WaypointParams::validate() const {
  checkRanges(*this);
  if (min_radius > max_radius) {
    throw ParameterError("parameter 'min_radius' = " + std::to_string(min_radius) +
                         ": must not exceed max_radius = " + std::to_string(max_radius));
  }
}

void VelocityParams::validate() const {
  checkRanges(*this);
  if (min_v > max_v) {
    throw ParameterError("parameter 'min_v' = " + std::to_string(min_v) +
                         ": must not exceed max_v = " + std::to_string(max_v));
  }
  if (sim_dt > sim_time) {
    throw ParameterError("parameter 'sim_dt' = " + std::to_string(sim_dt) +
                         ": must not exceed sim_time = " + std::to_string(sim_time));
  }
  if (tilt_margin >= std::min(max_roll, max_pitch)) {
    throw ParameterError("parameter 'tilt_margin' = " + std::to_string(tilt_margin) +
                         ": must be below max_roll and max_pitch");
  }
  if (sim_dt > prediction_time) {
    throw ParameterError("parameter 'sim_dt' = " + std::to_string(sim_dt) +
                         ": must not exceed prediction_time = " + std::to_string(prediction_time));
  }
}

}  // namespace terp_local_planner
