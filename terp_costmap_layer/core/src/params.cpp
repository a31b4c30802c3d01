#include "terp_costmap_layer/params.h"

#include "terp_costmap_layer/grid.h"

#include <cmath>
#include <sstream>

namespace terp_costmap_layer {

namespace {

[[noreturn]] void fail(const std::string& name, double value, const std::string& why) {
  std::ostringstream s;
  s << "parameter '" << name << "' = " << value << ": " << why;
  throw ParameterError(s.str());
}

}  // namespace

void ElevationMapParams::validate() const {
  checkRanges(*this);
  if (grid_size % 2 != 0) fail("grid_size", grid_size, "must be even (robot at cell n/2, n/2)");
  if (motion_band_max <= motion_band_min) {
    fail("motion_band_max", motion_band_max, "must exceed motion_band_min");
  }
  if (octree_resolution > resolution) {
    fail("octree_resolution", octree_resolution, "must not exceed resolution");
  }
  const double half_diagonal = GridGeometry{grid_size, resolution}.halfDiagonal();
  if (keep_radius < half_diagonal) {
    fail("keep_radius", keep_radius,
         "must cover the grid (>= " + std::to_string(half_diagonal) + " m for this grid)");
  }
  if (windowColumns() > kMaxWindowColumns) {
    fail("octree_resolution", octree_resolution,
         "the grid reaches " + std::to_string(windowColumns()) + " x " +
             std::to_string(windowColumns()) + " OctoMap columns, more than the " +
             std::to_string(kMaxWindowColumns) + " x " + std::to_string(kMaxWindowColumns) +
             " the mapper keeps; use a coarser octree_resolution");
  }
}

int ElevationMapParams::windowColumns() const {
  const double half_diagonal = GridGeometry{grid_size, resolution}.halfDiagonal();
  return 2 * (static_cast<int>(std::ceil(half_diagonal / octree_resolution)) + 2) + 1;
}

void CostParams::validate() const {
  checkRanges(*this);
  if (unknown_cells != "filled" && unknown_cells != "no_information") {
    throw ParameterError("parameter 'unknown_cells' = \"" + unknown_cells +
                         "\": must be \"filled\" or \"no_information\"");
  }
  if (cost_form != "shifted" && cost_form != "authors") {
    throw ParameterError("parameter 'cost_form' = \"" + cost_form +
                         "\": must be \"shifted\" or \"authors\"");
  }
}

CostForm CostParams::costForm() const {
  return cost_form == "authors" ? CostForm::kAuthors : CostForm::kShifted;
}

UnknownCellPolicy CostParams::unknownCellPolicy() const {
  return unknown_cells == "no_information" ? UnknownCellPolicy::kNoInformation
                                           : UnknownCellPolicy::kFilled;
}

void AttentionParams::validate() const {
  checkRanges(*this);
  if (attention_model.empty()) {
    throw ParameterError("parameter 'attention_model' is empty: use \"uniform\" or a file path");
  }
}

void TerrainCostmapParams::validate() const {
  elevation.validate();
  cost.validate();
  attention.validate();
  checkRanges(memory);
  const double side = elevation.grid_size * elevation.resolution;
  if (memory.memory_extent > 0 && memory.memory_extent < side) {
    throw ParameterError("parameter 'memory_extent' = " + std::to_string(memory.memory_extent) +
                         ": must be 0 (no memory) or at least the grid's side, " +
                         std::to_string(side) + " m");
  }
}

}  // namespace terp_costmap_layer
