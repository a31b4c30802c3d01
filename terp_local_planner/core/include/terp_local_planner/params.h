// Parameters of the TERP local planner core, declared once per field (see
// terp_costmap_layer/param_fields.h for the machinery: names, units, ranges, validation).
#pragma once

#include "terp_costmap_layer/param_fields.h"

namespace terp_local_planner {

using terp_costmap_layer::kUnbounded;
using terp_costmap_layer::ParameterError;
using terp_costmap_layer::ParamField;

/// Least-cost waypoint selection on the exploration arc (paper Sec. IV-D, Eq. 13-15).
/// k1, k2 and gamma_explore are not published; the defaults are our choice (REFERENCE.md).
struct WaypointParams {
  double gamma_explore = 90.0;   ///< [deg] angle of the arc A1 at the robot, bisected by the goal
  double k1 = 2.0;               ///< [m] Eq. 15 constant term
  double k2 = 50.0;              ///< [m x cost] Eq. 15 gain on 1 / mean(C in the circle)
  double min_radius = 2.0;       ///< [m] clamp of r_explore
  double max_radius = 4.5;       ///< [m] clamp of r_explore; also < r_sense (the map's reach)
  double distance_weight = 1.0;  ///< [cost/m] added to every edge: keeps paths short on flat ground
  double tie_tolerance = 1e-6;   ///< [cost x m] candidates this close to the minimum tie (Eq. 14)
  double inflation_radius = 0.55;  ///< [m] paths keep this clearance from lethal cells

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"gamma_explore", "deg", 1.0, 180.0, "arc angle A1 (A2 is twice it)"},
      s.gamma_explore);
    f(ParamField{"k1", "m", 0.0, 100.0, "r_explore = k1 + k2 / mean(C) (Eq. 15)"}, s.k1);
    f(ParamField{"k2", "m", 0.0, 1e6, "gain of 1 / mean(C) in Eq. 15"}, s.k2);
    f(ParamField{"min_radius", "m", 0.1, 1000.0, "smallest r_explore"}, s.min_radius);
    f(ParamField{"max_radius", "m", 0.1, 1000.0, "largest r_explore"}, s.max_radius);
    f(ParamField{"distance_weight", "cost/m", 0.0, 1e6, "per-metre edge cost besides C"},
      s.distance_weight);
    f(ParamField{"tie_tolerance", "", 0.0, kUnbounded, "cost difference that counts as a tie"},
      s.tie_tolerance);
    f(ParamField{"inflation_radius", "m", 0.0, 10.0, "clearance of paths from lethal cells"},
      s.inflation_radius);
  }
  void validate() const;
};

}  // namespace terp_local_planner
