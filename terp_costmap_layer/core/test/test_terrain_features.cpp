#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "terp_costmap_layer/terrain_features.h"
#include "test_support.h"

namespace terp_costmap_layer {
namespace {

TEST(NormalizedElevation, Equation3ByHand) {
  Grid e(2, 2);
  e << 0.0f, 0.13f, 0.5f, -0.2f;  // e_max - e_min = 0.7, so the offset is 0.07
  const Grid en = normalizedElevation(e, 0.13);
  EXPECT_NEAR(en(0, 0), -0.13f, 1e-6);         // below c: E - c
  EXPECT_FLOAT_EQ(en(0, 1), 0.0f);             // exactly at c: "otherwise" branch, no offset
  EXPECT_NEAR(en(1, 0), 0.37f + 0.07f, 1e-6);  // above c: E - c + 0.1 (e_max - e_min)
  EXPECT_NEAR(en(1, 1), -0.33f, 1e-6);
}

TEST(NormalizedElevation, FlatGridHasNoOffset) {
  const Grid en = normalizedElevation(Grid::Constant(4, 4, 0.5f), 0.13);
  EXPECT_TRUE(en.isApproxToConstant(0.37f, 1e-6f));  // span 0: E - c only
}

// A heading-aligned grid of heights h(forward, left) [m], all observed.
Grid heightGrid(int n, double res, double (*h)(double, double)) {
  const GridGeometry g{n, res};
  Grid e(n, n);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) e(r, c) = static_cast<float>(h(g.rowToForward(r), g.colToLeft(c)));
  }
  return e;
}

TEST(StepCells, AKerbOnFlatGroundIsAStepOfItsHeight) {
  Grid e = Grid::Zero(10, 10);
  e.rightCols(5).setConstant(0.2f);  // a 0.2 m kerb between columns 4 and 5
  const MaskGrid seen = MaskGrid::Constant(10, 10, true);
  const MaskGrid steps = stepCells(e, seen, 0.13);
  EXPECT_TRUE(steps.col(4).all() && steps.col(5).all()) << steps;
  EXPECT_EQ(steps.count(), 20);  // nothing else
  EXPECT_FALSE(stepCells(e, seen, 0.25).any()) << "lower than max_step";
  EXPECT_FALSE(stepCells(e, seen, 0.0).any()) << "0 = off";
}

TEST(StepCells, ASteepPlaneAndASmoothHillAreNoSteps) {
  // 30 deg: neighbouring cells differ by 0.29 m, more than twice max_step.
  const Grid plane = heightGrid(40, 0.5, [](double x, double y) { return 0.577 * x + 0.1 * y; });
  const MaskGrid seen = MaskGrid::Constant(40, 40, true);
  EXPECT_FALSE(stepCells(plane, seen, 0.13).any());
  // A 3 m Gaussian hill of 4 m sigma (up to 25 deg on its flanks).
  const Grid hill = heightGrid(
      40, 0.5, [](double x, double y) { return 3.0 * std::exp(-(x * x + y * y) / 32.0); });
  EXPECT_GT((hill.block(0, 1, 40, 39) - hill.block(0, 0, 40, 39)).cwiseAbs().maxCoeff(), 0.2f);
  EXPECT_FALSE(stepCells(hill, seen, 0.13).any());
}

TEST(StepCells, ARockOnASlopeIsFoundAndUnseenCellsAreNotJudged) {
  Grid e = heightGrid(20, 0.5, [](double x, double) { return 0.4 * x; });
  e(8, 12) += 0.15f;  // a 0.15 m rock: a step of 1.5 x 0.15 m on both its sides
  MaskGrid seen = MaskGrid::Constant(20, 20, true);
  const MaskGrid steps = stepCells(e, seen, 0.2);
  EXPECT_TRUE(steps(8, 12) && steps(8, 11) && steps(8, 13) && steps(7, 12) && steps(9, 12));
  EXPECT_EQ(steps.count(), 5) << steps;
  seen(8, 12) = false;  // a filled cell is not a measurement
  EXPECT_FALSE(stepCells(e, seen, 0.2).any());
  EXPECT_THROW(stepCells(e, MaskGrid::Constant(3, 3, true), 0.2), std::invalid_argument);
}

TEST(StepCells, TheSlopeReachAllowsForHeightsOffOnASlopeButNotOnLevelGround) {
  // A 30 deg plane rising along the rows (0.29 m per cell), with cell (10, 10) 0.1 m low: a
  // height taken at a sparse point short of the cell's top. Its edges along the slope differ
  // from their neighbours by 1.5 x 0.1 m.
  Grid e = heightGrid(20, 0.5, [](double x, double) { return 0.577 * x; });
  e(10, 10) -= 0.1f;
  const MaskGrid seen = MaskGrid::Constant(20, 20, true);
  EXPECT_TRUE(stepCells(e, seen, 0.13)(10, 10)) << "without the reach: a step";
  // 0.283 m (a 0.2 m column's diagonal) x slope 0.577 allows 0.16 m more.
  EXPECT_FALSE(stepCells(e, seen, 0.13, 0.283, 0.5).any());
  // The slope across the line counts as well: the same plane turned to rise along the columns.
  Grid across = heightGrid(20, 0.5, [](double, double y) { return 0.577 * y; });
  across(10, 10) -= 0.1f;
  EXPECT_TRUE(stepCells(across, seen, 0.13)(10, 10));
  EXPECT_FALSE(stepCells(across, seen, 0.13, 0.283, 0.5).any());
  // On level ground the reach allows nothing: a 0.2 m kerb is found cell for cell as without it.
  Grid kerb = Grid::Zero(10, 10);
  kerb.rightCols(5).setConstant(0.2f);
  const MaskGrid level = MaskGrid::Constant(10, 10, true);
  EXPECT_TRUE(stepCells(kerb, level, 0.13, 0.283, 0.5) == stepCells(kerb, level, 0.13));
  EXPECT_EQ(stepCells(kerb, level, 0.13, 0.283, 0.5).count(), 20);
  // A 0.3 m kerb across a 15 deg slope (0.134 m per cell): allowed 0.13 + 0.283 x 0.27 = 0.21 m.
  Grid sloped = heightGrid(10, 0.5, [](double x, double) { return 0.268 * x; });
  sloped.topRows(5).array() += 0.3f;
  const MaskGrid on_slope = stepCells(sloped, level, 0.13, 0.283, 0.5);
  EXPECT_TRUE(on_slope.row(4).all() && on_slope.row(5).all()) << on_slope;
  EXPECT_THROW(stepCells(e, seen, 0.13, -0.1, 0.5), std::invalid_argument);
  EXPECT_THROW(stepCells(e, seen, 0.13, 0.283, 0.0), std::invalid_argument);
}

TEST(FaceCells, ASpanAboveTheFaceHeightAndTheSlopesShareIsAFace) {
  // One cell per case: 0.2 m columns, max_face 0.15. On level ground (G 0) a 0.16 m span is a
  // face and a 0.14 m one is not; on a slope of G 0.5 the column's diagonal explains
  // sqrt(2) 0.2 0.5 = 0.141 m more, so 0.28 m is not a face there and 0.30 m is.
  Grid span(1, 4), gradient(1, 4);
  span << 0.16f, 0.14f, 0.28f, 0.30f;
  gradient << 0.0f, 0.0f, 0.5f, 0.5f;
  const MaskGrid faces = faceCells(span, gradient, 0.2, 0.15);
  EXPECT_TRUE(faces(0, 0));
  EXPECT_FALSE(faces(0, 1));
  EXPECT_FALSE(faces(0, 2));
  EXPECT_TRUE(faces(0, 3));
  EXPECT_FALSE(faceCells(span, gradient, 0.2, 0.0).any()) << "max_face 0 is off";
  EXPECT_FALSE(faceCells(Grid(), gradient, 0.2, 0.15).any()) << "no columns, no faces";
  EXPECT_EQ(faceCells(Grid(), gradient, 0.2, 0.15).rows(), 1);
  EXPECT_THROW(faceCells(Grid::Zero(2, 4), gradient, 0.2, 0.15), std::invalid_argument);
}

TEST(ElevationGradient, PlaneHasConstantMagnitudeEverywhere) {
  const int n = 12;
  const double res = 0.5;
  const GridGeometry g{n, res};
  Grid e(n, n);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) e(r, c) = 0.3f * g.rowToForward(r) + 0.4f * g.colToLeft(c);
  }
  const Grid grad = elevationGradient(e, res);
  EXPECT_TRUE(grad.isApproxToConstant(0.5f, 1e-5f)) << grad;  // |(0.3, 0.4)|, borders included
}

TEST(ElevationGradient, StepIsSeenByTheTwoCellsAroundIt) {
  Grid e = Grid::Zero(10, 10);
  e.rightCols(5).setConstant(1.0f);  // a 1 m step between columns 4 and 5
  const Grid grad = elevationGradient(e, 0.5);
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 10; ++c) {
      // central difference over 2 x 0.5 m: 1 m / 1 m on both sides of the step, 0 elsewhere
      EXPECT_FLOAT_EQ(grad(r, c), (c == 4 || c == 5) ? 1.0f : 0.0f) << r << "," << c;
    }
  }
}

TEST(HeadingGradientVector, QuadraticSlopeAheadNearestFirst) {
  const int n = 40;
  const double res = 0.5, k = 0.05;
  const GridGeometry g{n, res};
  Grid e(n, n);
  for (int r = 0; r < n; ++r) {
    const double x = g.rowToForward(r);
    e.row(r).setConstant(static_cast<float>(k * x * x));
  }
  const Eigen::VectorXf h = headingGradientVector(elevationGradient(e, res));
  ASSERT_EQ(h.size(), n / 2);
  for (int j = 1; j < n / 2; ++j) {
    EXPECT_NEAR(h(j - 1), 2 * k * j * res, 1e-5) << "cell " << j << " ahead";  // exact: quadratic
  }
  // Row 0 is the border: one-sided difference k ((n/2)^2 - (n/2 - 1)^2) res^2 / res.
  EXPECT_NEAR(h(n / 2 - 1), k * (n - 1) * res, 1e-5);
}

TEST(NearestNeighbourFill, SmallCaseByHand) {
  Grid v = Grid::Zero(3, 3);
  MaskGrid obs = MaskGrid::Constant(3, 3, false);
  v(0, 0) = 1;
  v(2, 2) = 9;
  obs(0, 0) = obs(2, 2) = true;
  nearestNeighbourFill(v, obs);
  EXPECT_EQ(v(0, 1), 1);  // distance 1 vs sqrt(5)
  EXPECT_EQ(v(1, 0), 1);
  EXPECT_EQ(v(2, 1), 9);
  EXPECT_EQ(v(1, 2), 9);
  EXPECT_EQ(v(0, 0), 1);  // observed cells keep their values
  EXPECT_EQ(v(2, 2), 9);
}

TEST(NearestNeighbourFill, MatchesBruteForceOnRandomMasks) {
  std::mt19937 rng(42);
  for (const double density : {0.01, 0.05, 0.3}) {
    const int rows = 31, cols = 37;
    Grid v(rows, cols);
    MaskGrid obs(rows, cols);
    std::bernoulli_distribution keep(density);
    for (int i = 0; i < rows * cols; ++i) {
      v.data()[i] = static_cast<float>(i);  // a unique value identifies the source cell
      obs.data()[i] = keep(rng);
    }
    obs(5, 7) = true;  // at least one
    const Grid source = v;
    nearestNeighbourFill(v, obs);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        int best = std::numeric_limits<int>::max();
        for (int rr = 0; rr < rows; ++rr) {
          for (int cc = 0; cc < cols; ++cc) {
            if (obs(rr, cc)) best = std::min(best, (rr - r) * (rr - r) + (cc - c) * (cc - c));
          }
        }
        const int src = static_cast<int>(v(r, c));
        const int sr = src / cols, sc = src % cols;
        ASSERT_TRUE(obs(sr, sc)) << "filled from an unobserved cell at " << r << "," << c;
        EXPECT_EQ((sr - r) * (sr - r) + (sc - c) * (sc - c), best) << r << "," << c;
        if (obs(r, c)) EXPECT_EQ(v(r, c), source(r, c));
      }
    }
  }
}

TEST(NearestNeighbourFill, NothingObservedLeavesValuesAndShapeMismatchThrows) {
  Grid v = Grid::Constant(4, 4, 2.0f);
  nearestNeighbourFill(v, MaskGrid::Constant(4, 4, false));
  EXPECT_TRUE(v.isApproxToConstant(2.0f));
  EXPECT_THROW(nearestNeighbourFill(v, MaskGrid::Constant(3, 4, true)), std::invalid_argument);
}

TEST(TerrainFeatures, MatchTheNumpyGoldenFiles) {
  using test::fixturePath;
  using test::readGrid;
  const Grid e = readGrid(fixturePath("terrain_elevation.txt"));
  const Grid en = normalizedElevation(e, 0.13);
  EXPECT_LT((en - readGrid(fixturePath("terrain_normalized_elevation.txt"))).cwiseAbs().maxCoeff(),
            1e-6f);
  const Grid grad = elevationGradient(e, 0.5);
  EXPECT_LT((grad - readGrid(fixturePath("terrain_gradient.txt"))).cwiseAbs().maxCoeff(), 1e-5f);
  const Grid h = readGrid(fixturePath("terrain_heading_gradient.txt"));
  const Eigen::VectorXf heading = headingGradientVector(grad);
  ASSERT_EQ(h.size(), heading.size());
  for (int i = 0; i < heading.size(); ++i) EXPECT_NEAR(heading(i), h.data()[i], 1e-5f);
}

}  // namespace
}  // namespace terp_costmap_layer
