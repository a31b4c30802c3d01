// The cost-map as the planner reads it: borrowed grids and where their cells lie.
#pragma once

#include "terp_local_planner/grid_dijkstra.h"

namespace terp_local_planner {

/// Non-owning: the grids must outlive every call that is given the view.
struct CostMapView {
  const Grid* cost = nullptr;        ///< C >= 0, e.g. scaled 0..100
  const MaskGrid* lethal = nullptr;  ///< impassable cells, same shape as `cost`
  CellMapping mapping;               ///< where cell (r, c) lies in the grid frame
  /// The ground's height E [m] (any offset), same shape as `cost`; optional: without it the
  /// tilt critic has nothing to judge (the DWA baseline, a costmap_2d master grid).
  const Grid* elevation = nullptr;
  /// Where E was measured (same shape as `cost`); optional: null = every cell. The tilt is
  /// judged on measured ground only (VelocityParams::tilt_observed_only).
  const MaskGrid* observed = nullptr;
  bool contains(const Cell& c) const {
    return c.row >= 0 && c.row < cost->rows() && c.col >= 0 && c.col < cost->cols();
  }
};

}  // namespace terp_local_planner
