// A world-aligned window of the ground seen so far: what the cost-map core's TerrainMemory hands
// out and the route (terp_local_planner/route.h) is planned over. Here, not in the cost-map core,
// because the planner's side reads it too: inside move_base the TERP layer lends its memory to
// the TERP global planner (terp_common/terrain_frame_registry.h).
#pragma once

#include "terp_common/grid.h"

namespace terp_common {

/// One window of the memory, world-aligned (CellMapping::worldAligned: row r along +y, column c
/// along +x). Cells never observed have observed false, cost 0, lethal false and E 0 (read E
/// with the mask, as the planner's tilt checks do).
struct MemoryWindow {
  CellMapping mapping;
  Grid elevation;     ///< [m] world height of the ground (E + the frame's reference height)
  Grid cost;          ///< the scaled cost 0..100 of the newest frame that observed the cell
  MaskGrid lethal;    ///< lethal in that frame (or the centre of one of its lethal cells fell in)
  MaskGrid observed;  ///< some frame observed the cell
  int rows() const { return static_cast<int>(cost.rows()); }
  int cols() const { return static_cast<int>(cost.cols()); }
};

}  // namespace terp_common
