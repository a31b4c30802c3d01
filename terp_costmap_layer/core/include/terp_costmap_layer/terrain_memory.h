// The ground the robot has seen, kept in the world-fixed (odom) frame: what the heading-aligned
// frames of TerrainCostmap said of each world-aligned cell when they last observed it. The
// route (terp_local_planner/route.h) is planned over it.
//
// Storage: square tiles of kTileCells x kTileCells cells, allocated where a frame writes and
// dropped once they lie wholly outside the square of side `extent` centred on the robot, so the
// memory never holds more than (ceil(extent / tile side) + 1)^2 tiles, wherever the robot drives.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "terp_common/memory_window.h"
#include "terp_costmap_layer/grid.h"

namespace terp_costmap_layer {

using terp_common::Cell;
using terp_common::CellMapping;
using terp_common::MemoryWindow;

class TerrainMemory {
 public:
  static constexpr int kTileCells = 64;

  /// `resolution` [m/cell] of the world-aligned cells, `extent` [m] the side of the square
  /// around the robot whose tiles are kept (> 0). Throws std::invalid_argument otherwise.
  TerrainMemory(double resolution, double extent);

  /// Writes one frame into the memory, then drops the tiles outside the square around `robot`.
  /// `frame_mapping` places the frame's cells in the world; `elevation` is E relative to
  /// `reference_z`. Each world cell whose centre lies in an observed frame cell takes that cell's
  /// E, cost and lethal flag, so a newer observation replaces an older one (an obstacle gone is
  /// gone). The centre of every observed lethal frame cell also marks the world cell it falls
  /// in lethal: a wall one frame cell thick stays closed however the grids are turned to each
  /// other. Unobserved frame cells (the nearest-neighbour fill) leave the memory unchanged.
  /// Throws std::invalid_argument when the grids' shapes differ.
  void update(const CellMapping& frame_mapping, const Grid& elevation, double reference_z,
              const Grid& cost, const MaskGrid& lethal, const MaskGrid& observed,
              const Eigen::Vector2d& robot);
  /// Forgets the cells within `reach` cells (a square) of those containing `points` [m, world
  /// x, y]: they read as never observed. For where a moving obstacle stood
  /// (ElevationMapper::forgottenColumns()) and the cells its presence made lethal around it.
  void forget(const std::vector<Eigen::Vector2d>& points, int reach = 0);
  /// Forgets everything (as ElevationMapper::clear() does).
  void clear() { tiles_.clear(); }

  /// The world-aligned cells covering `box` [m] (its corners' cells and every cell between).
  MemoryWindow window(const Eigen::AlignedBox2d& box) const;

  double resolution() const { return resolution_; }
  double extent() const { return extent_; }
  std::size_t tiles() const { return tiles_.size(); }
  /// Bytes held by the tiles' cells (what grows with the area driven, up to the extent's bound).
  std::size_t bytes() const { return tiles_.size() * sizeof(Tile); }
  /// The most tiles the memory can hold: (ceil(extent / tile side) + 1)^2.
  std::size_t maxTiles() const;
  /// The world-aligned cell containing `p` [m], and its centre.
  Cell cellOf(const Eigen::Vector2d& p) const;
  Eigen::Vector2d centreOf(const Cell& c) const;

 private:
  struct Tile {
    float elevation[kTileCells * kTileCells];
    float cost[kTileCells * kTileCells];
    std::uint8_t flags[kTileCells * kTileCells];  // kObserved | kLethal
  };
  static constexpr std::uint8_t kObserved = 1, kLethal = 2;
  static std::int64_t key(int tile_row, int tile_col);
  /// The key of the tile holding cell `c`, and `c`'s index within it.
  static std::int64_t locate(const Cell& c, int* index);
  Tile& tileAt(const Cell& c, int* index);
  const Tile* findTile(const Cell& c, int* index) const;
  void dropTilesAwayFrom(const Eigen::Vector2d& robot);

  double resolution_;
  double extent_;
  CellMapping world_;  ///< CellMapping::worldAligned(0, 0, resolution): cell (0, 0) at the origin
  std::unordered_map<std::int64_t, Tile> tiles_;
};

}  // namespace terp_costmap_layer
