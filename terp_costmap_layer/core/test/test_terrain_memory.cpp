#include <gtest/gtest.h>

#include <cmath>

#include "terp_costmap_layer/terrain_costmap.h"
#include "terp_costmap_layer/terrain_memory.h"

namespace terp_costmap_layer {
namespace {

constexpr int kN = 40;
constexpr double kRes = 0.5;

struct Frame {
  Grid elevation = Grid::Zero(kN, kN);
  Grid cost = Grid::Zero(kN, kN);
  MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  MaskGrid observed = MaskGrid::Constant(kN, kN, true);
};

void write(TerrainMemory& memory, const Frame& f, double x, double y, double yaw,
           double reference_z = 0.0) {
  memory.update(CellMapping::headingAligned(kN, kRes, x, y, yaw), f.elevation, reference_z, f.cost,
                f.lethal, f.observed, {x, y});
}

MemoryWindow around(const TerrainMemory& memory, double x, double y, double half) {
  return memory.window(Eigen::AlignedBox2d(Eigen::Vector2d(x - half, y - half),
                                           Eigen::Vector2d(x + half, y + half)));
}

TEST(TerrainMemory, EachWorldCellTakesTheFrameCellItsCentreLiesIn) {
  // A frame turned by 0.3 rad with a value of its own in every cell: a world cell holds the cost
  // and the world height (E + the reference) of the frame cell containing its centre.
  TerrainMemory memory(kRes, 200.0);
  Frame f;
  for (int r = 0; r < kN; ++r) {
    for (int c = 0; c < kN; ++c) {
      f.cost(r, c) = static_cast<float>(r + c);
      f.elevation(r, c) = static_cast<float>(0.01 * r - 0.02 * c);
    }
  }
  const double x = 3.2, y = -1.7, yaw = 0.3, z = 5.0;
  write(memory, f, x, y, yaw, z);
  const CellMapping frame = CellMapping::headingAligned(kN, kRes, x, y, yaw);
  const MemoryWindow w = around(memory, x, y, 12.0);
  int inside = 0;
  for (int r = 0; r < w.rows(); ++r) {
    for (int c = 0; c < w.cols(); ++c) {
      const Cell fc = frame.cellOf(w.mapping.centreOf({r, c}));
      const bool in = fc.row >= 0 && fc.row < kN && fc.col >= 0 && fc.col < kN;
      ASSERT_EQ(w.observed(r, c), in) << r << ", " << c;
      if (!in) {
        EXPECT_EQ(w.elevation(r, c), 0.0f);
        continue;
      }
      ++inside;
      EXPECT_EQ(w.cost(r, c), f.cost(fc.row, fc.col));
      EXPECT_FLOAT_EQ(w.elevation(r, c), static_cast<float>(f.elevation(fc.row, fc.col) + z));
      EXPECT_FALSE(w.lethal(r, c));
    }
  }
  // The frame's 20 m x 20 m square covers about 1600 world cells of 0.5 m.
  EXPECT_NEAR(inside, kN * kN, 80);
}

TEST(TerrainMemory, ALethalWallStaysClosedWhenTheGridsAreTurned) {
  // A wall one frame cell thick across the frame, the frame turned by 0.4 rad: the world cells
  // holding the wall's cell centres are lethal, and each is an 8-neighbour of the next, so no
  // path of the planner's Dijkstra (no corner cut past a lethal cell) slips through.
  TerrainMemory memory(kRes, 200.0);
  Frame f;
  for (int c = 0; c < kN; ++c) f.lethal(10, c) = true;
  const double yaw = 0.4;
  write(memory, f, 0.0, 0.0, yaw);
  const CellMapping frame = CellMapping::headingAligned(kN, kRes, 0.0, 0.0, yaw);
  const MemoryWindow w = around(memory, 0.0, 0.0, 15.0);
  Cell previous{-1000, -1000};
  for (int c = 0; c < kN; ++c) {
    const Cell wc = w.mapping.cellOf(frame.centreOf({10, c}));
    ASSERT_TRUE(w.lethal(wc.row, wc.col)) << "wall cell " << c;
    if (c > 0) {
      EXPECT_LE(std::abs(wc.row - previous.row), 1);
      EXPECT_LE(std::abs(wc.col - previous.col), 1);
    }
    previous = wc;
  }
}

TEST(TerrainMemory, UnobservedCellsKeepWhatWasSeenAndNewObservationsReplaceIt) {
  TerrainMemory memory(kRes, 200.0);
  Frame first;
  first.cost.setConstant(10.0f);
  first.lethal(5, 5) = true;    // a lethal cell the next frame sees clear
  first.lethal(30, 30) = true;  // one the next frame does not see
  write(memory, first, 0.0, 0.0, 0.0);
  Frame second;
  second.cost.setConstant(50.0f);
  second.observed.bottomRows(kN / 2).setConstant(false);  // behind the robot: the fill
  write(memory, second, 0.0, 0.0, 0.0);
  const CellMapping frame = CellMapping::headingAligned(kN, kRes, 0.0, 0.0, 0.0);
  const MemoryWindow w = around(memory, 0.0, 0.0, 12.0);
  const Cell ahead = w.mapping.cellOf(frame.centreOf({5, 5}));
  const Cell behind = w.mapping.cellOf(frame.centreOf({30, 30}));
  EXPECT_FALSE(w.lethal(ahead.row, ahead.col));  // seen clear: the obstacle is gone
  EXPECT_EQ(w.cost(ahead.row, ahead.col), 50.0f);
  EXPECT_TRUE(w.lethal(behind.row, behind.col));  // not seen again: remembered
  EXPECT_EQ(w.cost(behind.row, behind.col), 10.0f);
}

TEST(TerrainMemory, StaysBoundedOverAKilometreAndForgetsWhatLiesBeyondItsExtent) {
  TerrainMemory memory(kRes, 100.0);
  Frame f;
  f.cost.setConstant(1.0f);
  for (int step = 0; step <= 1000; ++step) {
    write(memory, f, 1.0 * step, 0.3 * step, 0.2);
    ASSERT_LE(memory.tiles(), memory.maxTiles()) << "step " << step;
  }
  // Tiles of 64 cells are 32 m wide: a 100 m square touches at most ceil(100 / 32) + 1 = 5 in a
  // row, and each tile holds E and the cost (float) and one byte of flags per cell.
  EXPECT_EQ(memory.maxTiles(), 25u);
  EXPECT_EQ(TerrainMemory(kRes, 200.0).maxTiles(), 64u);  // the default: 64 x 36 KiB = 2.4 MB
  EXPECT_EQ(memory.bytes(), memory.tiles() * 64u * 64u * 9u);
  EXPECT_FALSE(around(memory, 0.0, 0.0, 5.0).observed.any());      // the start: dropped
  EXPECT_TRUE(around(memory, 1000.0, 300.0, 5.0).observed.all());  // where the robot is
  memory.clear();
  EXPECT_EQ(memory.tiles(), 0u);
  EXPECT_FALSE(around(memory, 1000.0, 300.0, 5.0).observed.any());
}

TEST(TerrainMemory, RefusesBadSizesAndMismatchedFrames) {
  EXPECT_THROW(TerrainMemory(0.0, 100.0), std::invalid_argument);
  EXPECT_THROW(TerrainMemory(0.5, -1.0), std::invalid_argument);
  EXPECT_THROW(TerrainMemory(0.5, std::nan("")), std::invalid_argument);
  TerrainMemory memory(kRes, 100.0);
  Frame f;
  f.observed = MaskGrid::Constant(kN, kN - 2, true);
  EXPECT_THROW(write(memory, f, 0, 0, 0), std::invalid_argument);
}

TEST(TerrainMemory, TheCostmapWritesEveryFrameIntoItAndClearsItWithTheOctoMap) {
  TerrainCostmapParams params;
  ElevationMap e;
  e.geometry = {params.elevation.grid_size, params.elevation.resolution};
  e.pose = {10.0, 20.0, 1.0, 0.5};
  e.reference_z = 1.0;
  e.elevation = Grid::Zero(kN, kN);
  e.elevation(4, 20) = 0.5;  // a step ahead: lethal (max_step)
  e.observed = MaskGrid::Constant(kN, kN, true);
  TerrainCostmap costmap(params);
  ASSERT_NE(costmap.memory(), nullptr);
  const TerrainFrame frame = costmap.computeFromElevation(e);
  const CellMapping placed = e.geometry.placedAt(10.0, 20.0, 0.5);
  const MemoryWindow w = around(*costmap.memory(), 10.0, 20.0, 12.0);
  const Cell step = w.mapping.cellOf(placed.centreOf({4, 20}));
  EXPECT_TRUE(frame.cost.lethal(4, 20));
  EXPECT_TRUE(w.lethal(step.row, step.col));
  EXPECT_FLOAT_EQ(w.elevation(step.row, step.col), 1.5f);
  costmap.clear();
  EXPECT_EQ(costmap.memory()->tiles(), 0u);

  params.memory.memory_extent = 0.0;
  EXPECT_EQ(TerrainCostmap(params).memory(), nullptr);
  params.memory.memory_extent = 10.0;  // smaller than the 20 m grid
  EXPECT_THROW(params.validate(), ParameterError);
}

}  // namespace
}  // namespace terp_costmap_layer
