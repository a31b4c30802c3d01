// The simulation support of scan_simulator.h: simulateScan's ceiling (the benchmark's scans use
// it) and HeightfieldScene, the simulated LiDAR's ray caster (the pytest of the simulation
// compares it with pybullet's ray test on the simulated worlds).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "terp_costmap_layer/scan_simulator.h"

namespace terp_costmap_layer {
namespace {

double hills(double x, double y) {
  return 1.2 * std::sin(0.25 * x) * std::cos(0.2 * y) + 0.3 * std::cos(0.8 * x + 0.4 * y);
}

TEST(ScanSimulator, ACeilingAboveTheTerrainChangesNoHitAndACeilingBelowItIsWrong) {
  ScanPattern pattern;
  pattern.azimuth_samples = 200;
  const RobotPose sensor{0.5, -1.0, hills(0.5, -1.0) + 0.6, 0.3};
  const PointMatrix all = simulateScan(hills, sensor, pattern);
  pattern.ceiling = 1.5;  // the hills reach 1.2 + 0.3 m
  const PointMatrix capped = simulateScan(hills, sensor, pattern);
  ASSERT_EQ(capped.rows(), all.rows());
  EXPECT_EQ((capped - all).cwiseAbs().maxCoeff(), 0.0f);
  pattern.ceiling = -10.0;  // a ceiling below the terrain loses the rising rays' hits
  EXPECT_LT(simulateScan(hills, sensor, pattern).rows(), all.rows());
  pattern.ceiling = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(simulateScan(hills, sensor, pattern), std::invalid_argument);
}

// Heights pybullet's heightfield gives under vertical rays on this grid (one raised sample, one
// half-raised; probed once with pybullet's rayTest): each cell is split along the diagonal from
// (ix + 1, iy) to (ix, iy + 1).
TEST(HeightfieldScene, TriangulatesCellsAsBulletDoes) {
  Grid h = Grid::Zero(4, 5);  // rows y, columns x, 1 m apart
  h(1, 1) = 1.0f;
  h(2, 3) = 0.5f;
  const HeightfieldScene scene(h, 0.0, 0.0, 1.0);
  const struct {
    double x, y, z;
  } probes[] = {{1.25, 1.25, 0.5},  {0.75, 0.75, 0.5},  {1.25, 0.75, 0.75},  {0.75, 1.25, 0.75},
                {1.5, 1.5, 0.0},    {0.5, 0.5, 0.0},    {1.5, 0.5, 0.5},     {0.5, 1.5, 0.5},
                {3.25, 2.25, 0.25}, {2.75, 1.75, 0.25}, {3.25, 1.75, 0.375}, {2.75, 2.25, 0.375}};
  Eigen::MatrixX3d down(1, 3);
  down << 0, 0, -1;
  for (const auto& p : probes) {
    const RayHits hits = scene.cast(Eigen::Vector3d(p.x, p.y, 5.0), down, 10.0);
    EXPECT_EQ(hits.hit(0), 0) << p.x << ", " << p.y;
    EXPECT_NEAR(5.0 - hits.range(0), p.z, 1e-9) << p.x << ", " << p.y;
  }
  // Beyond the grid there is no terrain; a ray above every cell hits nothing.
  EXPECT_EQ(scene.cast(Eigen::Vector3d(6.0, 1.0, 5.0), down, 10.0).hit(0), -1);
  Eigen::MatrixX3d level(1, 3);
  level << 1, 0, 0;
  EXPECT_EQ(scene.cast(Eigen::Vector3d(-1.0, 1.0, 1.01), level, 10.0).hit(0), -1);
  EXPECT_EQ(scene.cast(Eigen::Vector3d(-1.0, 1.0, 0.99), level, 10.0).hit(0), 0);
}

TEST(HeightfieldScene, CylindersAreHitOnTheSideAndTheCapAndReportedByIndex) {
  const HeightfieldScene flat(Grid::Zero(50, 50), -5.0, -5.0, 0.2);
  HeightfieldScene scene = flat;
  scene.setCylinders(
      {SceneCylinder{3.0, 0.0, 0.0, 1.0, 0.5}, SceneCylinder{0.0, 3.0, 0.0, 2.0, 0.3}});
  Eigen::MatrixX3d dirs(4, 3);
  const double down = -std::sqrt(0.5);
  dirs << 1, 0, 0,              // the first cylinder's side at x = 2.5
      0, 1, 0,                  // the second's at y = 2.7
      std::sqrt(0.5), 0, down,  // down at 45 deg from 1.5 m: the ground at x = 1.5
      0, -1, 0;                 // nothing that way within 3 m (the grid ends at -5)
  const RayHits hits = scene.cast(Eigen::Vector3d(0, 0, 0.5), dirs.topRows(2), 10.0);
  EXPECT_EQ(hits.hit(0), 1);
  EXPECT_NEAR(hits.range(0), 2.5, 1e-9);
  EXPECT_EQ(hits.hit(1), 2);
  EXPECT_NEAR(hits.range(1), 2.7, 1e-9);
  const RayHits from_high = scene.cast(Eigen::Vector3d(0, 0, 1.5), dirs.bottomRows(2), 3.0);
  EXPECT_EQ(from_high.hit(0), 0);
  EXPECT_NEAR(from_high.range(0), 1.5 * std::sqrt(2.0), 1e-9);
  EXPECT_EQ(from_high.hit(1), -1);
  EXPECT_EQ(from_high.range(1), 3.0);
  // Straight down onto the first cylinder's cap.
  Eigen::MatrixX3d vertical(1, 3);
  vertical << 0, 0, -1;
  const RayHits cap = scene.cast(Eigen::Vector3d(3.1, 0.1, 3.0), vertical, 10.0);
  EXPECT_EQ(cap.hit(0), 1);
  EXPECT_NEAR(cap.range(0), 2.0, 1e-9);
  EXPECT_THROW(scene.setCylinders({SceneCylinder{0, 0, 1.0, 0.5, 0.3}}), std::invalid_argument);
  EXPECT_THROW(HeightfieldScene(Grid::Zero(1, 5), 0, 0, 1), std::invalid_argument);
  EXPECT_THROW(scene.cast(Eigen::Vector3d(0, 0, std::nan("")), vertical, 1.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace terp_costmap_layer
