// The attention-weighted navigation cost-map (paper Eq. 11-12) and its costmap_2d encoding.
#pragma once

#include <cstdint>
#include <vector>

#include "terp_costmap_layer/grid.h"
#include "terp_costmap_layer/params.h"

namespace terp_costmap_layer {

/// costmap_2d cell values (the contract of costmap_2d/cost_values.h, restated).
namespace costmap_values {
constexpr std::uint8_t kFree = 0;
constexpr std::uint8_t kMaxTraversable = 252;  ///< highest value a TERP traversable cell takes
constexpr std::uint8_t kInscribed = 253;       ///< never written by TERP
constexpr std::uint8_t kLethal = 254;
constexpr std::uint8_t kNoInformation = 255;
}  // namespace costmap_values

/// One frame's cost-map on the robot-centred heading-aligned grid.
struct CostMap {
  Grid raw;     ///< C = (E_N + slope_weight G) (element-wise) A (Eq. 11; see CostForm)
  Grid scaled;  ///< C min-max scaled to 0..100 (authors' scale)
  MaskGrid
      lethal;  ///< scaled > c_max (Eq. 12), or on a step (TerrainCostmap, CostParams::max_step)
};

/// Eq. 11-12: C = T * A with the terrain term T = E_N + slope_weight G (cost_form "authors") or
/// T = E_N - min E_N + slope_weight G, C = T * A / mean|A| ("shifted"); scaled = 100 (C - min C) /
/// max(max C - min C, min_cost_span), or all zero when that span is 0; lethal where scaled >
/// c_max. `gradient` is G = |grad E| (elevationGradient()). Throws std::invalid_argument if the
/// shapes differ or an input is not finite.
CostMap computeCostMap(const Grid& normalized_elevation, const Grid& gradient,
                       const Grid& attention, const CostParams& params);

/// costmap_2d values for one frame: traversable cells map linearly from scaled 0..c_max onto
/// 0..252 (rounded), lethal cells are 254. Cells not in `observed` are written as the filled cost
/// (UnknownCellPolicy::kFilled) or 255 (kNoInformation). An observed cell is never 255.
CostGrid toCostmapValues(const CostMap& cost, const MaskGrid& observed, const CostParams& params);

/// A world-aligned (x, y axes of the world-fixed frame) window of costmap_2d values.
struct WorldCostWindow {
  double origin_x = 0;    ///< [m] world x of the lower-left corner of cell (0, 0)
  double origin_y = 0;    ///< [m]
  double resolution = 0;  ///< [m/cell]
  int size_x = 0;         ///< cells along world x
  int size_y = 0;         ///< cells along world y
  /// size_y x size_x values, data[iy * size_x + ix]; 255 where the heading grid does not reach.
  std::vector<std::uint8_t> data;
  /// Cell bounds [min, max) actually covered, in indices of the target grid passed in
  /// (see resampleToWorld()).
  int min_ix = 0, min_iy = 0, max_ix = 0, max_iy = 0;
};

/// Resamples a heading-aligned grid of costmap_2d values into a world-aligned target grid with the
/// given origin [m] and resolution [m/cell] (the costmap_2d master grid). Only the target cells
/// whose centres lie inside the heading-aligned square are returned; each takes the value of the
/// heading cell containing its centre (nearest neighbour). The window spans target indices
/// [min_ix, max_ix) x [min_iy, max_iy), which may be negative or beyond the target's size; the
/// caller clips to its grid.
WorldCostWindow resampleToWorld(const CostGrid& values, const GridGeometry& geometry,
                                const RobotPose& pose, double target_origin_x,
                                double target_origin_y, double target_resolution);

}  // namespace terp_costmap_layer
