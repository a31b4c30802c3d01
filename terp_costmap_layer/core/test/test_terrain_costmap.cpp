#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "golden_tolerance.h"
#include "terp_costmap_layer/scan_simulator.h"
#include "terp_costmap_layer/terrain_costmap.h"
#include "terp_costmap_layer/terrain_features.h"
#include "test_support.h"

namespace terp_costmap_layer {
namespace {

using test::fixturePath;
using test::readGrid;

// The chain with the paper's scaling (CostParams::paper()): what the golden files and the
// tests of Eq. 11-12 below assume.
TerrainCostmapParams paperParams() {
  TerrainCostmapParams p;
  p.cost = CostParams::paper();
  return p;
}

TEST(TerrainCostmap, GoldenElevationThroughTheWholeChain) {
  REQUIRE_TORCH();
  TerrainCostmapParams p = paperParams();
  p.attention.attention_model = fixturePath("attention_fixture.pt");
  TerrainCostmap costmap(p);
  ElevationMap e;
  e.geometry = {40, 0.5};
  e.elevation = readGrid(fixturePath("terrain_elevation.txt"));
  e.observed = MaskGrid::Constant(40, 40, true);
  const TerrainFrame f = costmap.computeFromElevation(e);
  const auto maxDiff = [](const Grid& a, const Grid& b) { return (a - b).cwiseAbs().maxCoeff(); };
  // The tolerances the fixture's writer derived from each step's float32 roundings.
  const std::string tolerances = fixturePath("terrain_tolerances.json");
  const auto atol = [&](const std::string& key) {
    return static_cast<float>(terp_test::jsonNumber(tolerances, key));
  };
  EXPECT_LE(
      maxDiff(f.normalized_elevation, readGrid(fixturePath("terrain_normalized_elevation.txt"))),
      atol("normalized_elevation"));
  EXPECT_LE(maxDiff(f.gradient, readGrid(fixturePath("terrain_gradient.txt"))), atol("gradient"));
  EXPECT_LE(maxDiff(f.attention, readGrid(fixturePath("attention_fixture.golden_output.txt"))),
            terp_test::goldenAtol(fixturePath("attention_fixture")));
  EXPECT_LE(maxDiff(f.cost.scaled, readGrid(fixturePath("terrain_cost_scaled.txt"))),
            atol("cost_scaled"));
  EXPECT_EQ(f.heading_gradient.size(), 20);
}

TEST(TerrainCostmap, ScanOfABoxMakesItLethalAndLeavesFlatGroundFree) {
  // Flat ground with a 1 m box 5-6 m ahead; uniform attention (TERP without attention).
  const HeightField terrain = [](double x, double y) {
    return (x > 5.0 && x < 6.0 && std::abs(y) < 1.0) ? 1.0 : 0.0;
  };
  TerrainCostmap costmap(paperParams());
  const RobotPose pose{0, 0, 0, 0};
  const PointMatrix scan = simulateScan(terrain, RobotPose{0, 0, 0.6, 0});
  EXPECT_GT(scan.rows(), 5000);
  costmap.addCloud(scan, pose);
  const TerrainFrame f = costmap.compute(pose);
  const GridGeometry& g = f.elevation.geometry;
  // The sensor (0.6 m) sees the box's front face at x = 5 m, not its top: the cell of the face is
  // observed, with the highest face hit within one ring spacing (2 deg at 5 m) of the top edge.
  const int box_row = g.forwardToRow(5.05), box_col = g.leftToCol(0.0);
  EXPECT_TRUE(f.elevation.observed(box_row, box_col));
  EXPECT_NEAR(f.elevation.elevation(box_row, box_col), 1.0, 0.18);
  EXPECT_FALSE(f.elevation.observed(g.forwardToRow(5.7), box_col)) << "occluded behind the face";
  EXPECT_TRUE(f.cost.lethal(box_row, box_col));
  EXPECT_EQ(f.costmap_values(box_row, box_col), costmap_values::kLethal);
  EXPECT_FALSE(f.elevation.observed(g.centre(), g.centre())) << "VLP-16 blind spot at the robot";
  EXPECT_FALSE(f.cost.lethal(g.centre(), g.centre()));
  EXPECT_EQ(f.costmap_values(g.forwardToRow(-5.0), box_col), costmap_values::kFree);
  EXPECT_GT(f.timings.total(), 0.0);
}

TEST(TerrainCostmap, EmptyCloudIsAllUnobservedAndNothingLethal) {
  TerrainCostmapParams p;
  p.cost.unknown_cells = "no_information";
  TerrainCostmap costmap(p);
  costmap.addCloud(PointMatrix(0, 3), RobotPose{});
  const TerrainFrame f = costmap.compute(RobotPose{});
  EXPECT_FALSE(f.elevation.observed.any());
  EXPECT_FALSE(f.cost.lethal.any());
  EXPECT_TRUE((f.costmap_values.array() == costmap_values::kNoInformation).all());
}

TEST(TerrainCostmap, AKerbIsLethalAtAnyScaling) {
  // Flat ground with a 0.2 m kerb 3 m ahead and a 2 m hill behind to the left that sets the
  // frame's range: by the per-frame scaling alone the kerb is cheap.
  ElevationMap e;
  e.geometry = {40, 0.5};
  e.elevation = Grid::Zero(40, 40);
  e.observed = MaskGrid::Constant(40, 40, true);
  const GridGeometry& g = e.geometry;
  for (int r = 0; r <= g.forwardToRow(3.0); ++r) e.elevation.row(r).setConstant(0.2f);
  for (int r = 0; r < 40; ++r) {
    for (int c = 0; c < 40; ++c) {
      const double x = g.rowToForward(r) + 6.0, y = g.colToLeft(c) - 8.0;
      e.elevation(r, c) += static_cast<float>(2.0 * std::exp(-(x * x + y * y) / 8.0));
    }
  }
  const int kerb = g.forwardToRow(3.0), centre = g.centre();
  for (const double span : {0.0, 1.0, 10.0}) {
    for (const double max_step : {0.0, 0.13}) {
      TerrainCostmapParams p = paperParams();
      p.cost.min_cost_span = span;
      p.cost.max_step = max_step;
      const TerrainFrame f = TerrainCostmap(p).computeFromElevation(e);
      if (max_step > 0) {
        EXPECT_TRUE(f.cost.lethal(kerb, centre) && f.cost.lethal(kerb + 1, centre))
            << "span " << span;
        EXPECT_EQ(f.costmap_values(kerb, centre), costmap_values::kLethal);
      }
      EXPECT_FALSE(f.cost.lethal(centre, centre)) << "span " << span << ", step " << max_step;
    }
  }
  TerrainCostmapParams wide = paperParams();
  wide.cost.min_cost_span = 10.0;  // a 0.2 m kerb is 2 % of a 10 m span: not lethal by scaling
  EXPECT_FALSE(TerrainCostmap(wide).computeFromElevation(e).cost.lethal(kerb, centre));
}

TEST(TerrainCostmap, ADitchWhoseFloorNoRayReachesIsLethalByItsFarWall) {
  // Level ground with a ditch 0.5 m deep across the robot's way, its floor from 3.0 to 4.15 m
  // ahead of where the robot stops, between vertical walls; the robot drives up from 3 m
  // farther back, a scan every metre. From 0.6 m up no VLP-16 ring ever reaches the floor: the
  // near ground stops the lowest rings, the ones that clear the near rim meet the far wall, each
  // scan a little lower down it. The far wall's cell is measured at the rim's height and the
  // floor's cells are filled from the rims, so the cells' highest points show level ground
  // (max_face 0: nothing lethal). The far wall's column spans the face: with the default
  // max_face its cell is lethal, across the whole width ahead.
  const HeightField terrain = [](double x, double) { return (x > 3.0 && x < 4.15) ? -0.5 : 0.0; };
  TerrainCostmapParams p;
  ASSERT_GT(p.cost.max_face, 0.0);
  ASSERT_GT(p.cost.max_step, 0.0);
  TerrainCostmap with_faces(p);
  p.cost.max_face = 0.0;
  TerrainCostmap without(p);
  ScanPattern pattern;
  pattern.azimuth_samples = 900;
  for (const double x : {-3.0, -2.0, -1.0, 0.0}) {
    const PointMatrix scan = simulateScan(terrain, RobotPose{x, 0, 0.6, 0}, pattern);
    const Eigen::Vector3d origin(x, 0, 0.6);
    with_faces.addCloud(scan, RobotPose{x, 0, 0, 0}, origin);
    without.addCloud(scan, RobotPose{x, 0, 0, 0}, origin);
  }
  const RobotPose pose{0, 0, 0, 0};
  const TerrainFrame f = with_faces.compute(pose), blind = without.compute(pose);
  const GridGeometry& g = f.elevation.geometry;
  const int wall = g.forwardToRow(4.15), col = g.leftToCol(0.0);
  EXPECT_FALSE(f.elevation.observed(g.forwardToRow(3.5), col)) << "no point on the floor";
  EXPECT_TRUE(f.elevation.observed(wall, col));
  EXPECT_NEAR(f.elevation.elevation(wall, col), 0.0, 0.06) << "the rim's height";
  // Straight ahead the wall's hits reach 0.21 m down (ring -11 deg from 3 m) and 0.03 m down
  // (-9 deg from 3 m, -5 deg from 6 m).
  EXPECT_NEAR(f.elevation.column_span(wall, col), 0.18, 0.01);
  for (int c = g.leftToCol(1.5); c <= g.leftToCol(-1.5); ++c) {
    EXPECT_FALSE(blind.cost.lethal(wall, c)) << "column " << c;
    EXPECT_TRUE(f.cost.lethal(wall, c)) << "column " << c;
  }
  // Level ground stays free: before the ditch, beyond it, behind the robot; and nothing nearer
  // than the far wall turns lethal.
  for (const double ahead : {-3.0, 1.5, 6.0}) {
    EXPECT_FALSE(f.cost.lethal(g.forwardToRow(ahead), col)) << ahead << " m ahead";
  }
  for (int r = wall + 1; r < g.size; ++r) {
    for (int c = g.leftToCol(4.0); c <= g.leftToCol(-4.0); ++c) {
      EXPECT_FALSE(f.cost.lethal(r, c)) << "cell " << r << ", " << c;
    }
  }
}

TEST(TerrainCostmap, OnASteepSlopeScannedFromAMovingRobotStepsAreLeftOnlyAtTheFrontier) {
  // A 30 deg plane rising ahead and to the left, scanned with a VLP-16 pattern (1.5 cm range
  // noise) every 0.1 m over the last 2 m driven (10 Hz at 1 m/s), the robot turned 20 deg to
  // the octree's axes. Each cell's height is the highest point its 0.2 m columns caught, which
  // on the slope lies up to a column's diagonal times the slope off the cell's top: compared as
  // exact, those heights make steps of a plane. The step rule allows for that in OctoMap maps.
  // What it still marks lies at the edge of the measured ground, where a cell holds a ring's
  // hits or two; the frontier moves on as the robot does.
  const HeightField plane = [](double x, double y) { return 0.5 * x + 0.3 * y; };
  TerrainCostmapParams p;
  const double max_step = p.cost.max_step;
  ASSERT_GT(max_step, 0.0);
  TerrainCostmap with_steps(p);
  p.cost.max_step = 0.0;
  TerrainCostmap without(p);
  ScanPattern pattern;
  pattern.range_noise = 0.015;
  const double yaw = 20.0 * M_PI / 180.0;
  for (int i = 0; i <= 20; ++i) {
    const double along = -2.0 + 0.1 * i;
    const double x = along * std::cos(yaw), y = along * std::sin(yaw), z = plane(x, y);
    pattern.seed = static_cast<std::uint32_t>(i);
    const PointMatrix scan = simulateScan(plane, RobotPose{x, y, z + 0.6, yaw}, pattern);
    const Eigen::Vector3d origin(x, y, z + 0.6);
    with_steps.addCloud(scan, RobotPose{x, y, z, yaw}, origin);
    without.addCloud(scan, RobotPose{x, y, z, yaw}, origin);
  }
  const TerrainFrame f = with_steps.compute(RobotPose{0, 0, 0, yaw});
  const TerrainFrame base = without.compute(RobotPose{0, 0, 0, yaw});
  const MaskGrid& seen = f.elevation.observed;
  ASSERT_GT(seen.count(), 600);
  const auto exact = stepCells(f.elevation.elevation, seen, max_step);
  ASSERT_GT(exact.count(), 50) << "the heights taken as exact make steps of the plane";
  const MaskGrid added = f.cost.lethal.array() && !base.cost.lethal.array();
  EXPECT_LE(added.count() * 10, exact.count()) << added;
  const int n = static_cast<int>(seen.rows());
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      if (!added(r, c)) continue;
      bool frontier = false;
      for (int dr = -2; dr <= 2; ++dr) {
        for (int dc = -2; dc <= 2; ++dc) {
          const int rr = r + dr, cc = c + dc;
          frontier = frontier || (rr >= 0 && rr < n && cc >= 0 && cc < n && !seen(rr, cc));
        }
      }
      EXPECT_TRUE(frontier) << "a step in the middle of the measured plane at " << r << ", " << c;
    }
  }
}

TEST(TerrainCostmap, UnobservedCellsCappedBelowCMaxAreNeverLethal) {
  // Observed flat ground ahead; behind the robot a 3 m crest, observed, and the ground behind it
  // unobserved and filled with the crest's height, as a LiDAR map fills an occluded valley.
  ElevationMap e;
  e.geometry = {40, 0.5};
  e.elevation = Grid::Zero(40, 40);
  e.observed = MaskGrid::Constant(40, 40, true);
  for (int r = 30; r < 40; ++r) {
    e.elevation.row(r).setConstant(3.0f);
    if (r > 31) e.observed.row(r).setConstant(false);
  }
  TerrainCostmapParams authors = paperParams();
  const TerrainFrame a = TerrainCostmap(authors).computeFromElevation(e);
  ASSERT_TRUE(a.cost.lethal.row(35).all()) << "by the scaling alone the filled valley is lethal";
  TerrainCostmapParams capped = paperParams();
  capped.cost.unobserved_max_cost = capped.cost.c_max;
  const TerrainFrame c = TerrainCostmap(capped).computeFromElevation(e);
  EXPECT_FALSE(c.cost.lethal.bottomRows(8).any()) << "unobserved: costly, passable";
  EXPECT_LE(c.cost.scaled.bottomRows(8).maxCoeff(), capped.cost.c_max);
  EXPECT_TRUE(c.cost.lethal.row(30).all()) << "the observed crest stays lethal";
  EXPECT_TRUE((c.cost.scaled.topRows(30).array() == a.cost.scaled.topRows(30).array()).all());
  EXPECT_NE(c.costmap_values(35, 20), costmap_values::kLethal);
}

TEST(SensorToWorld, RoundsEachPointOnceAndKeepsNonFinitePoints) {
  // A sensor 300 m out, turned about a skew axis: a float32 transform would be several ulps off
  // on many of these points; the double transform rounded once is the exact result rounded,
  // but where double rounding strikes (about 1e-8 per coordinate, none among these seeds).
  Eigen::Isometry3d to_world = Eigen::Isometry3d::Identity();
  to_world.translate(Eigen::Vector3d(312.37, -287.91, 4.13));
  to_world.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coordinate(-30.f, 30.f);
  PointMatrix points(1000, 3);
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    for (int k = 0; k < 3; ++k) points(i, k) = coordinate(rng);
  }
  points(5, 1) = std::nanf("");
  const PointMatrix world = sensorToWorld(points, to_world);
  ASSERT_EQ(world.rows(), points.rows());
  EXPECT_TRUE(std::isnan(world(5, 1))) << "a non-finite point stays non-finite for the mapper";
  using Long = Eigen::Matrix<long double, 3, 1>;
  const Eigen::Matrix<long double, 3, 3> r = to_world.linear().cast<long double>();
  const Long t = to_world.translation().cast<long double>();
  int off = 0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    if (i == 5) continue;
    const Long exact = r * points.row(i).transpose().cast<long double>() + t;
    for (int k = 0; k < 3; ++k) off += static_cast<float>(exact[k]) != world(i, k);
  }
  EXPECT_EQ(off, 0) << "coordinates not rounded once from the exact transform";
}

TEST(TerrainCostmap, SensorCloudIsTheWorldCloudWithClearingFromTheSensor) {
  // A 1 m box 4-5 m ahead of a sensor at (1, 2, 0.6).
  const HeightField terrain = [](double x, double y) {
    return (x > 5.0 && x < 6.0 && std::abs(y - 2.0) < 1.0) ? 1.0 : 0.0;
  };
  const PointMatrix world = simulateScan(terrain, RobotPose{1.0, 2.0, 0.6, 0.0});
  Eigen::Isometry3d to_world = Eigen::Isometry3d::Identity();
  to_world.translate(Eigen::Vector3d(1.0, 2.0, 0.6));
  const PointMatrix local = world.rowwise() - Eigen::RowVector3f(1.f, 2.f, 0.6f);
  const RobotPose robot{1.0, 2.0, 0.0, 0.0};
  TerrainCostmap a{TerrainCostmapParams{}}, b{TerrainCostmapParams{}};
  a.addSensorCloud(local, to_world, robot);
  b.addCloud(sensorToWorld(local, to_world), robot, Eigen::Vector3d(1.0, 2.0, 0.6));
  const TerrainFrame fa = a.compute(robot), fb = b.compute(robot);
  EXPECT_GT(fa.elevation.observed.count(), 0);
  EXPECT_TRUE(fa.cost.lethal.any()) << "the box";
  EXPECT_TRUE(fa.elevation.observed == fb.elevation.observed);
  EXPECT_TRUE(fa.elevation.elevation == fb.elevation.elevation);
}

TEST(TerrainCostmap, BadModelPathFailsAtConstruction) {
  REQUIRE_TORCH();
  TerrainCostmapParams p;
  p.attention.attention_model = "/nonexistent/attention.pt";
  EXPECT_THROW(TerrainCostmap{p}, ModelLoadError);
}

}  // namespace
}  // namespace terp_costmap_layer
