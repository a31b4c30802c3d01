#include <gtest/gtest.h>

#include <random>

#include "terp_costmap_layer/cost_map.h"
#include "test_support.h"

namespace terp_costmap_layer {
namespace {

namespace cv = costmap_values;

Grid row(std::initializer_list<float> values) {
  Grid g(1, static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (float v : values) g(0, i++) = v;
  return g;
}

// The cost-map without a slope term (G = 0).
CostMap costOf(const Grid& en, const Grid& a, const CostParams& p) {
  return computeCostMap(en, Grid::Zero(en.rows(), en.cols()), a, p);
}

TEST(CostMap, ScalesToHundredAndThresholdsAboveCMax) {
  CostParams p = CostParams::paper();  // c_max 80
  const Grid en = row({0.f, 4.f, 5.f, 2.f});
  const CostMap c = costOf(en, Grid::Ones(1, 4), p);
  EXPECT_FLOAT_EQ(c.scaled(0, 0), 0.f);
  EXPECT_FLOAT_EQ(c.scaled(0, 1), 80.f);  // exactly C_max: not lethal (Eq. 12 is strict)
  EXPECT_FLOAT_EQ(c.scaled(0, 2), 100.f);
  EXPECT_FLOAT_EQ(c.scaled(0, 3), 40.f);
  EXPECT_FALSE(c.lethal(0, 1));
  EXPECT_TRUE(c.lethal(0, 2));
  EXPECT_EQ(c.lethal.count(), 1);
  p.c_max = 30.0;
  EXPECT_EQ(costOf(en, Grid::Ones(1, 4), p).lethal.count(), 3);
}

TEST(CostMap, SlopeWeightAddsTheGradientBeforeTheAttention) {
  // Low but steep ground (cell 1) against high flat ground (cell 2).
  const Grid en = row({0.f, 0.f, 0.5f});
  const Grid g = row({0.f, 1.f, 0.f});
  CostParams p = CostParams::paper();
  EXPECT_FLOAT_EQ(computeCostMap(en, g, Grid::Ones(1, 3), p).raw(0, 1), 0.f)
      << "off in the paper's cost";
  p.slope_weight = 0.25;
  const CostMap c = computeCostMap(en, g, Grid::Ones(1, 3), p);
  EXPECT_FLOAT_EQ(c.raw(0, 1), 0.25f);
  EXPECT_FLOAT_EQ(c.scaled(0, 1), 50.f);
  // weighted by A / mean|A| like E_N: mean|A| = 4/3
  const CostMap w = computeCostMap(en, g, row({1.f, 2.f, 1.f}), p);
  EXPECT_FLOAT_EQ(w.raw(0, 1), 0.25f * 2.f * 0.75f);
  EXPECT_FLOAT_EQ(w.raw(0, 2), 0.5f * 0.75f);
  p.cost_form = "authors";
  const CostMap a = computeCostMap(row({-0.13f, -0.13f, 0.5f}), g, row({1.f, 2.f, 1.f}), p);
  EXPECT_FLOAT_EQ(a.raw(0, 0), -0.13f);
  EXPECT_FLOAT_EQ(a.raw(0, 1), (-0.13f + 0.25f) * 2.f);
  EXPECT_THROW(computeCostMap(en, Grid::Zero(1, 2), Grid::Ones(1, 3), p), std::invalid_argument);
}

TEST(CostMap, AttentionWeightsTheElevationElementWise) {
  const Grid en = row({1.f, 1.f, -0.13f});
  const Grid a = row({0.f, 2.f, 1.f});
  CostParams authors = CostParams::paper();
  authors.cost_form = "authors";
  const CostMap c = costOf(en, a, authors);
  EXPECT_FLOAT_EQ(c.raw(0, 0), 0.f);
  EXPECT_FLOAT_EQ(c.raw(0, 1), 2.f);
  EXPECT_FLOAT_EQ(c.raw(0, 2), -0.13f);
  EXPECT_TRUE(c.lethal(0, 1));
  // shifted (default): (E_N - min E_N) * A / mean|A|, mean|A| = 1 here
  const CostMap s = costOf(en, a, CostParams::paper());
  EXPECT_FLOAT_EQ(s.raw(0, 0), 0.f);
  EXPECT_FLOAT_EQ(s.raw(0, 1), 2.26f);
  EXPECT_FLOAT_EQ(s.raw(0, 2), 0.f);
}

TEST(CostMap, ShiftedFormNeverMakesAttendedLowGroundCheaper) {
  // Two cells of flat ground below the clearance (E_N = -0.13), the second strongly attended,
  // and one raised cell. The authors' product makes the attended flat cell the minimum, so the
  // other flat cell scales to 45 and the raised one to 100; shifted, both flat cells cost 0.
  const Grid en = row({-0.13f, -0.13f, 0.5f});
  const Grid a = row({1.f, 5.f, 1.f});
  CostParams authors = CostParams::paper();
  authors.cost_form = "authors";
  const CostMap c = costOf(en, a, authors);
  EXPECT_NEAR(c.scaled(0, 0), 100.f * 0.52f / 1.15f, 1e-3);
  EXPECT_FLOAT_EQ(c.scaled(0, 1), 0.f);
  const CostMap s = costOf(en, a, CostParams::paper());
  EXPECT_FLOAT_EQ(s.scaled(0, 0), 0.f);
  EXPECT_FLOAT_EQ(s.scaled(0, 1), 0.f);
  EXPECT_FLOAT_EQ(s.scaled(0, 2), 100.f);
  // A / mean|A| puts min_cost_span in metres whatever the model's scale: 10 x A, same map
  CostParams floor = CostParams::paper();
  floor.min_cost_span = 1.0;
  const CostMap once = costOf(en, a, floor), ten = costOf(en, a * 10.f, floor);
  EXPECT_TRUE(once.scaled.isApprox(ten.scaled));
  EXPECT_NEAR(once.scaled(0, 2), 100.f * 0.63f * 3.f / 7.f, 1e-3);  // mean|A| = 7/3
}

TEST(CostMap, UniformMaskGivesTheSameScaledMapInBothForms) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.f, 2.f);
  Grid en(6, 6);
  for (Eigen::Index i = 0; i < en.size(); ++i) en.data()[i] = u(rng);
  CostParams authors = CostParams::paper();
  authors.cost_form = "authors";
  EXPECT_TRUE(
      costOf(en, Grid::Ones(6, 6), authors)
          .scaled.isApprox(costOf(en, Grid::Ones(6, 6), CostParams::paper()).scaled, 1e-5f));
}

TEST(CostMap, FlatMapsAreFreeAndMinSpanKeepsNearFlatOnesFree) {
  const CostMap flat = costOf(Grid::Constant(3, 3, -0.13f), Grid::Ones(3, 3), CostParams::paper());
  EXPECT_TRUE(flat.scaled.isZero());
  EXPECT_FALSE(flat.lethal.any());

  const Grid pebble = row({0.f, 0.f, 0.01f});  // 1 cm of unevenness
  EXPECT_TRUE(costOf(pebble, Grid::Ones(1, 3), CostParams::paper()).lethal(0, 2))
      << "per-frame min-max (authors) stretches any bump to 100";
  CostParams floor = CostParams::paper();
  floor.min_cost_span = 1.0;
  const CostMap c = costOf(pebble, Grid::Ones(1, 3), floor);
  EXPECT_FLOAT_EQ(c.scaled(0, 2), 1.f);
  EXPECT_FALSE(c.lethal.any());
}

TEST(CostMap, BadInputThrows) {
  EXPECT_THROW(costOf(Grid::Zero(2, 2), Grid::Ones(3, 3), CostParams::paper()),
               std::invalid_argument);
  Grid nan = Grid::Zero(2, 2);
  nan(1, 1) = std::nanf("");
  EXPECT_THROW(costOf(nan, Grid::Ones(2, 2), CostParams::paper()), std::invalid_argument);
}

TEST(CostmapValues, LinearUpToCMaxLethalAndUnknownPolicies) {
  CostParams p = CostParams::paper();
  const CostMap c = costOf(row({0.f, 4.f, 5.f, 2.f}), Grid::Ones(1, 4), p);
  MaskGrid observed = MaskGrid::Constant(1, 4, true);
  observed(0, 3) = false;
  const CostGrid filled = toCostmapValues(c, observed, p);
  EXPECT_EQ(filled(0, 0), cv::kFree);
  EXPECT_EQ(filled(0, 1), cv::kMaxTraversable);  // scaled 80 = C_max -> 252
  EXPECT_EQ(filled(0, 2), cv::kLethal);
  EXPECT_EQ(filled(0, 3), 126);  // unobserved, filled cost 40 -> 252 * 40 / 80
  p.unknown_cells = "no_information";
  const CostGrid no_info = toCostmapValues(c, observed, p);
  EXPECT_EQ(no_info(0, 3), cv::kNoInformation);
  EXPECT_EQ(no_info(0, 2), cv::kLethal);
}

TEST(CostmapValues, ObservedCellsAreNeverNoInformationOrInscribed) {
  std::mt19937 rng(7);
  std::normal_distribution<float> height(0.f, 1.f);
  CostParams p = CostParams::paper();
  p.unknown_cells = "no_information";
  for (int trial = 0; trial < 50; ++trial) {
    Grid en(20, 20), a(20, 20);
    for (int i = 0; i < 400; ++i) {
      en.data()[i] = height(rng);
      a.data()[i] = std::abs(height(rng));
    }
    p.c_max = 100.0 * trial / 49.0;
    const CostGrid v = toCostmapValues(costOf(en, a, p), MaskGrid::Constant(20, 20, true), p);
    EXPECT_FALSE((v.array() == cv::kNoInformation).any());
    EXPECT_FALSE((v.array() == cv::kInscribed).any());
  }
}

TEST(CostMap, MatchesTheNumpyGoldenFiles) {
  using test::fixturePath;
  using test::readGrid;
  const Grid en = readGrid(fixturePath("terrain_normalized_elevation.txt"));
  const Grid a = readGrid(fixturePath("attention_fixture.golden_output.txt"));
  const CostMap c = costOf(en, a, CostParams::paper());
  const Grid scaled = readGrid(fixturePath("terrain_cost_scaled.txt"));
  // A is the golden grid itself, so only C's own float32 arithmetic differs from numpy's: about
  // 8 roundings (the mean |A|, the product, the shift, the span, the scaling) of values up to
  // 100 x max(raw) / span = 125 here, twice (two implementations): 2 x 8 x 2^-24 x 125 = 1.2e-4.
  EXPECT_LT((c.scaled - scaled).cwiseAbs().maxCoeff(), 1e-3f);
  // Lethal cells compare exactly only while no golden value lies within that of C_max.
  EXPECT_GT((scaled.array() - static_cast<float>(CostParams::paper().c_max)).abs().minCoeff(),
            1e-3f);
  const CostGrid v = toCostmapValues(c, MaskGrid::Constant(40, 40, true), CostParams::paper());
  const Grid golden = readGrid(fixturePath("terrain_costmap_values.txt"));
  EXPECT_EQ((golden.array() == 254.f).count(), (v.array() == cv::kLethal).count());
  EXPECT_LE((v.cast<float>() - golden).cwiseAbs().maxCoeff(), 1.f);  // rounding ties only
}

CostGrid randomValues(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(0, 252);
  CostGrid v(n, n);
  for (int i = 0; i < n * n; ++i) v.data()[i] = static_cast<std::uint8_t>(d(rng));
  return v;
}

TEST(ResampleToWorld, IdentityAtZeroYawOnAMatchingGrid) {
  const GridGeometry g{40, 0.5};
  const CostGrid v = randomValues(40, 1);
  // The square spans forward/left in [-9.75, 10.25]; a target origin at -9.75 aligns the cells.
  const WorldCostWindow w = resampleToWorld(v, g, RobotPose{}, -9.75, -9.75, 0.5);
  ASSERT_EQ(w.size_x, 40);
  ASSERT_EQ(w.size_y, 40);
  EXPECT_EQ(w.min_ix, 0);
  EXPECT_EQ(w.max_iy, 40);
  for (int iy = 0; iy < 40; ++iy) {
    for (int ix = 0; ix < 40; ++ix) {
      ASSERT_EQ(w.data[iy * 40 + ix], v(39 - ix, 39 - iy)) << ix << "," << iy;
    }
  }
}

TEST(ResampleToWorld, QuarterTurnRotatesTheGrid) {
  const GridGeometry g{40, 0.5};
  const CostGrid v = randomValues(40, 2);
  // Facing +y: forward = world y, left = -world x.
  const WorldCostWindow w = resampleToWorld(v, g, RobotPose{0, 0, 0, M_PI / 2}, -10.25, -9.75, 0.5);
  ASSERT_EQ(w.size_x, 40);
  ASSERT_EQ(w.size_y, 40);
  for (int iy = 0; iy < 40; ++iy) {
    for (int ix = 0; ix < 40; ++ix)
      ASSERT_EQ(w.data[iy * 40 + ix], v(39 - iy, ix)) << ix << "," << iy;
  }
}

TEST(ResampleToWorld, DiagonalHeadingLeavesCornersUncoveredAndOffsetsIndices) {
  const GridGeometry g{40, 0.5};
  const CostGrid v = CostGrid::Constant(40, 40, 7);
  const WorldCostWindow w = resampleToWorld(v, g, RobotPose{50, 20, 0, M_PI / 4}, 0.0, 0.0, 0.25);
  EXPECT_NEAR(w.origin_x, 50 - 10.25 * std::sqrt(2.0), 0.25 + 1e-9);
  EXPECT_EQ(w.min_ix, static_cast<int>(std::floor(w.origin_x / 0.25)));
  EXPECT_EQ(w.data.front(), cv::kNoInformation);  // a corner of the bounding box
  EXPECT_EQ(w.data[(w.size_y / 2) * w.size_x + w.size_x / 2], 7);
  const auto covered = std::count(w.data.begin(), w.data.end(), 7);
  // The square has 20 m x 20 m = 6400 cells of 0.25 m; its bounding box about twice that.
  EXPECT_NEAR(static_cast<double>(covered), 6400.0, 200.0);
}

}  // namespace
}  // namespace terp_costmap_layer
