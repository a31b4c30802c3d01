// The cost-map the planner plans on, owned and checked: what CostMapView borrows. Every source
// reaches the planner through makePlannerMap() (the Python bindings' arrays, the TerrainFrame
// message of terp_costmap_node, the move_base plugin's frame or master grid), so each is refused
// for the same reasons.
#pragma once

#include <optional>

#include "terp_local_planner/cost_map_view.h"

namespace terp_local_planner {

struct PlannerMap {
  Grid cost;                         ///< C >= 0 (0..100 from the cost-map core)
  MaskGrid lethal;                   ///< impassable cells
  CellMapping mapping;               ///< where cell (r, c) lies
  std::optional<Grid> elevation;     ///< E [m]: the tilt checks' ground; none = tilt-blind
  std::optional<MaskGrid> observed;  ///< where E was measured; none = every cell
  /// Valid while this map lives.
  CostMapView view() const {
    return {&cost, &lethal, mapping, elevation ? &*elevation : nullptr,
            observed ? &*observed : nullptr};
  }
  /// Whether the tilt checks have ground to judge (an elevation came with the cost).
  bool hasElevation() const { return elevation.has_value(); }
};

/// A PlannerMap of these grids. Throws std::invalid_argument saying what is wrong: an empty
/// grid, shapes that differ, a cost that is negative or not finite, an elevation that is not
/// finite, an observed mask without an elevation, a mapping whose steps are not finite, not
/// orthogonal, of different or non-positive length.
PlannerMap makePlannerMap(Grid cost, MaskGrid lethal, const CellMapping& mapping,
                          std::optional<Grid> elevation = std::nullopt,
                          std::optional<MaskGrid> observed = std::nullopt);

}  // namespace terp_local_planner
