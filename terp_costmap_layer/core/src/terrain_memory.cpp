#include "terp_costmap_layer/terrain_memory.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace terp_costmap_layer {

namespace {

int floorDiv(int a, int b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

}  // namespace

TerrainMemory::TerrainMemory(double resolution, double extent)
    : resolution_(resolution),
      extent_(extent),
      world_(CellMapping::worldAligned(0.0, 0.0, resolution)) {
  if (!(resolution > 0) || !std::isfinite(resolution) || !(extent > 0) || !std::isfinite(extent)) {
    throw std::invalid_argument("TerrainMemory: resolution " + std::to_string(resolution) +
                                " and extent " + std::to_string(extent) +
                                " must be positive and finite");
  }
}

std::int64_t TerrainMemory::key(int tile_row, int tile_col) {
  return (static_cast<std::int64_t>(tile_row) << 32) ^
         static_cast<std::int64_t>(static_cast<std::uint32_t>(tile_col));
}

std::int64_t TerrainMemory::locate(const Cell& c, int* index) {
  const int tr = floorDiv(c.row, kTileCells), tc = floorDiv(c.col, kTileCells);
  *index = (c.row - tr * kTileCells) * kTileCells + (c.col - tc * kTileCells);
  return key(tr, tc);
}

TerrainMemory::Tile& TerrainMemory::tileAt(const Cell& c, int* index) {
  auto [it, inserted] = tiles_.try_emplace(locate(c, index));
  if (inserted) {
    Tile& t = it->second;
    std::fill(std::begin(t.elevation), std::end(t.elevation),
              std::numeric_limits<float>::quiet_NaN());
    std::fill(std::begin(t.cost), std::end(t.cost), 0.0f);
    std::fill(std::begin(t.flags), std::end(t.flags), std::uint8_t{0});
  }
  return it->second;
}

const TerrainMemory::Tile* TerrainMemory::findTile(const Cell& c, int* index) const {
  const auto it = tiles_.find(locate(c, index));
  return it == tiles_.end() ? nullptr : &it->second;
}

Cell TerrainMemory::cellOf(const Eigen::Vector2d& p) const {
  return world_.cellOf(p);
}

Eigen::Vector2d TerrainMemory::centreOf(const Cell& c) const {
  return world_.centreOf(c);
}

std::size_t TerrainMemory::maxTiles() const {
  const auto side = static_cast<std::size_t>(std::ceil(extent_ / (kTileCells * resolution_))) + 1;
  return side * side;
}

void TerrainMemory::forget(const std::vector<Eigen::Vector2d>& points, int reach) {
  for (const Eigen::Vector2d& p : points) {
    const Cell centre = cellOf(p);
    for (int dr = -reach; dr <= reach; ++dr) {
      for (int dc = -reach; dc <= reach; ++dc) {
        int i = 0;
        const auto it = tiles_.find(locate({centre.row + dr, centre.col + dc}, &i));
        if (it == tiles_.end()) continue;
        it->second.elevation[i] = std::numeric_limits<float>::quiet_NaN();  // as a fresh tile's
        it->second.cost[i] = 0.0f;
        it->second.flags[i] = 0;
      }
    }
  }
}

void TerrainMemory::update(const CellMapping& frame, const Grid& elevation, double reference_z,
                           const Grid& cost, const MaskGrid& lethal, const MaskGrid& observed,
                           const Eigen::Vector2d& robot) {
  const Eigen::Index n = cost.rows(), m = cost.cols();
  if (elevation.rows() != n || elevation.cols() != m || lethal.rows() != n || lethal.cols() != m ||
      observed.rows() != n || observed.cols() != m) {
    throw std::invalid_argument("TerrainMemory::update: the frame's grids differ in shape");
  }
  // The world cells whose centres the frame covers: those within the box of its corners.
  Eigen::AlignedBox2d box;
  for (const Eigen::Index r : {Eigen::Index{0}, n - 1}) {
    for (const Eigen::Index c : {Eigen::Index{0}, m - 1}) {
      const Eigen::Vector2d centre = frame.centreOf({static_cast<int>(r), static_cast<int>(c)});
      const Eigen::Vector2d half = 0.5 * (frame.row_step.cwiseAbs() + frame.col_step.cwiseAbs());
      box.extend(centre - half);
      box.extend(centre + half);
    }
  }
  const Cell lo = cellOf(box.min()), hi = cellOf(box.max());
  for (int row = lo.row; row <= hi.row; ++row) {
    for (int col = lo.col; col <= hi.col; ++col) {
      const Cell f = frame.cellOf(centreOf({row, col}));
      if (f.row < 0 || f.row >= n || f.col < 0 || f.col >= m || !observed(f.row, f.col)) continue;
      int i = 0;
      Tile& t = tileAt({row, col}, &i);
      t.elevation[i] = static_cast<float>(elevation(f.row, f.col) + reference_z);
      t.cost[i] = cost(f.row, f.col);
      t.flags[i] = kObserved | (lethal(f.row, f.col) ? kLethal : 0);
    }
  }
  for (Eigen::Index r = 0; r < n; ++r) {
    for (Eigen::Index c = 0; c < m; ++c) {
      if (!lethal(r, c) || !observed(r, c)) continue;
      int i = 0;
      Tile& t = tileAt(cellOf(frame.centreOf({static_cast<int>(r), static_cast<int>(c)})), &i);
      if (!(t.flags[i] & kObserved)) {  // a cell no centre of the frame fell in
        t.elevation[i] = static_cast<float>(elevation(r, c) + reference_z);
        t.cost[i] = cost(r, c);
      }
      t.flags[i] = kObserved | kLethal;
    }
  }
  dropTilesAwayFrom(robot);
}

void TerrainMemory::dropTilesAwayFrom(const Eigen::Vector2d& robot) {
  const Cell lo = cellOf(robot - Eigen::Vector2d::Constant(extent_ / 2));
  const Cell hi = cellOf(robot + Eigen::Vector2d::Constant(extent_ / 2));
  const int tr0 = floorDiv(lo.row, kTileCells), tr1 = floorDiv(hi.row, kTileCells);
  const int tc0 = floorDiv(lo.col, kTileCells), tc1 = floorDiv(hi.col, kTileCells);
  for (auto it = tiles_.begin(); it != tiles_.end();) {
    const int tr = static_cast<int>(it->first >> 32);
    const int tc = static_cast<int>(static_cast<std::int32_t>(it->first & 0xffffffff));
    if (tr < tr0 || tr > tr1 || tc < tc0 || tc > tc1) {
      it = tiles_.erase(it);
    } else {
      ++it;
    }
  }
}

MemoryWindow TerrainMemory::window(const Eigen::AlignedBox2d& box) const {
  const Cell lo = cellOf(box.min()), hi = cellOf(box.max());
  const int rows = std::max(0, hi.row - lo.row + 1), cols = std::max(0, hi.col - lo.col + 1);
  MemoryWindow w;
  w.mapping = CellMapping::worldAligned(lo.col * resolution_, lo.row * resolution_, resolution_);
  w.elevation = Grid::Zero(rows, cols);
  w.cost = Grid::Zero(rows, cols);
  w.lethal = MaskGrid::Constant(rows, cols, false);
  w.observed = MaskGrid::Constant(rows, cols, false);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      int i = 0;
      const Tile* t = findTile({lo.row + r, lo.col + c}, &i);
      if (t == nullptr || !(t->flags[i] & kObserved)) continue;
      w.elevation(r, c) = t->elevation[i];
      w.cost(r, c) = t->cost[i];
      w.lethal(r, c) = (t->flags[i] & kLethal) != 0;
      w.observed(r, c) = true;
    }
  }
  return w;
}

}  // namespace terp_costmap_layer
