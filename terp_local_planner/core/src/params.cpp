#include "terp_local_planner/params.h"

#include <string>

namespace terp_local_planner {

void WaypointParams::validate() const {
  terp_costmap_layer::checkRanges(*this);
  if (min_radius > max_radius) {
    throw ParameterError("parameter 'min_radius' = " + std::to_string(min_radius) +
                         ": must not exceed max_radius = " + std::to_string(max_radius));
  }
}

}  // namespace terp_local_planner
