// The one grid convention (terp_common/grid.h), pinned down: GridGeometry's robot-frame
// conversions and CellMapping's placements agree with each other and with costmap_2d.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "terp_common/grid.h"

namespace terp_common {
namespace {

TEST(Grid, RobotSitsInTheCentreCellAheadIsUpLeftIsLeft) {
  const GridGeometry g{40, 0.5};
  EXPECT_EQ(g.forwardToRow(0.0), 20);
  EXPECT_EQ(g.leftToCol(0.0), 20);
  EXPECT_EQ(g.forwardToRow(3.0), 14);  // ahead: smaller row
  EXPECT_EQ(g.leftToCol(1.0), 18);     // left: smaller column
  EXPECT_DOUBLE_EQ(g.rowToForward(14), 3.0);
  EXPECT_DOUBLE_EQ(g.colToLeft(18), 1.0);
  const CellMapping h = g.placedAt();
  EXPECT_EQ(h.cellOf({0.0, 0.0}), (Cell{20, 20}));
  EXPECT_EQ(h.cellOf({3.0, 0.0}), (Cell{14, 20}));
  EXPECT_EQ(h.cellOf({0.0, 1.0}), (Cell{20, 18}));
  EXPECT_TRUE(h.centreOf({14, 18}).isApprox(Eigen::Vector2d(3.0, 1.0)));
  EXPECT_DOUBLE_EQ(h.resolution(), 0.5);
}

TEST(Grid, BordersGoToTheHigherIndex) {
  EXPECT_EQ(nearestIndex(1.5), 2);
  EXPECT_EQ(nearestIndex(-0.5), 0);
  EXPECT_EQ(nearestIndex(-0.50001), -1);
  const GridGeometry g{40, 0.5};
  EXPECT_EQ(g.forwardToRow(0.25), 20);  // between rows 19 and 20: row 20
  EXPECT_EQ(g.forwardToRow(-0.25), 21);
  EXPECT_EQ(g.placedAt().cellOf({0.25, 0.0}).row, 20);
  EXPECT_EQ(g.placedAt().cellOf({-0.25, 0.0}).row, 21);
}

TEST(Grid, GeometryAndHeadingAlignedMappingAgreeEverywhere) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-15.0, 15.0), yaw(-M_PI, M_PI);
  for (const GridGeometry g : {GridGeometry{40, 0.5}, GridGeometry{160, 0.125}}) {
    for (int k = 0; k < 2000; ++k) {
      const double x = pos(rng), y = pos(rng), th = yaw(rng);
      const Eigen::Vector2d p(pos(rng), pos(rng));
      const double dx = p.x() - x, dy = p.y() - y;
      const double forward = std::cos(th) * dx + std::sin(th) * dy;
      const double left = -std::sin(th) * dx + std::cos(th) * dy;
      const Cell c = g.placedAt(x, y, th).cellOf(p);
      // Equal except within rounding of a border.
      const double rf = g.centre() - forward / g.resolution, cl = g.centre() - left / g.resolution;
      if (std::abs(rf - std::floor(rf) - 0.5) > 1e-9) EXPECT_EQ(c.row, g.forwardToRow(forward));
      if (std::abs(cl - std::floor(cl) - 0.5) > 1e-9) EXPECT_EQ(c.col, g.leftToCol(left));
      const Eigen::Vector2d centre = g.placedAt(x, y, th).centreOf(c);
      EXPECT_LE((centre - p).cwiseAbs().maxCoeff(), g.resolution * std::sqrt(2.0) / 2 + 1e-9);
    }
  }
}

TEST(Grid, WorldAlignedMapsAsCostmap2dWorldToMap) {
  const double ox = -5.0, oy = 2.0, res = 0.25;
  const CellMapping w = CellMapping::worldAligned(ox, oy, res);
  EXPECT_EQ(w.cellOf({ox + 0.3, oy + 0.6}), (Cell{2, 1}));  // row from y, column from x
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(0.0, 10.0);
  for (int k = 0; k < 1000; ++k) {
    const double wx = ox + d(rng), wy = oy + d(rng);
    const Cell c = w.cellOf({wx, wy});
    EXPECT_EQ(c.col, static_cast<int>(std::floor((wx - ox) / res)));
    EXPECT_EQ(c.row, static_cast<int>(std::floor((wy - oy) / res)));
  }
}

TEST(Grid, DistanceToACellSquareIsZeroInsideAndEuclideanOutside) {
  EXPECT_DOUBLE_EQ(distanceToCellSquare(0.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(distanceToCellSquare(0.5, -0.5), 0.0);                  // on the corner
  EXPECT_DOUBLE_EQ(distanceToCellSquare(-2.0, 0.3), 1.5);                  // beside an edge
  EXPECT_DOUBLE_EQ(distanceToCellSquare(1.0, 1.0), std::hypot(0.5, 0.5));  // diagonal neighbour
}

TEST(Grid, HalfDiagonalCoversEveryCell) {
  const GridGeometry g{40, 0.5};
  double far = 0;
  for (int r = 0; r < g.size; ++r)
    for (int c = 0; c < g.size; ++c)
      far = std::max(far, std::hypot(g.rowToForward(r), g.colToLeft(c)) + g.resolution);
  EXPECT_GE(g.halfDiagonal(), far - 1e-9);
}

}  // namespace
}  // namespace terp_common
