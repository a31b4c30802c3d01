// Clearing along the rays of a scan (ElevationMapper, clearing_rays): what left the scene leaves
// the map within a documented number of scans, and static terrain is not eroded.
#include <gtest/gtest.h>

#include <cmath>

#include "terp_costmap_layer/elevation_mapper.h"
#include "terp_costmap_layer/scan_simulator.h"

namespace terp_costmap_layer {
namespace {

constexpr double kSensorHeight = 0.6;  // [m] above the ground, as the simulated VLP-16

double flat(double, double) {
  return 0.0;
}

// A 0.8 m box, 1.5 m x 1.5 m, 4 m ahead of the robot at the origin.
double withBox(double x, double y) {
  return (x > 3.25 && x < 4.75 && std::abs(y) < 0.75) ? 0.8 : 0.0;
}

double hills(double x, double y) {
  return 1.2 * std::sin(0.25 * x) * std::cos(0.2 * y) + 0.3 * std::cos(0.8 * x + 0.4 * y);
}

struct Robot {
  RobotPose pose;  // the ground below the sensor, heading along +x
  Eigen::Vector3d sensor() const { return {pose.x, pose.y, pose.z + kSensorHeight}; }
};

PointMatrix scan(const HeightField& terrain, const Robot& robot, std::uint32_t seed) {
  ScanPattern pattern;
  pattern.azimuth_samples = 900;
  pattern.range_noise = 0.015;
  pattern.seed = seed;
  RobotPose sensor = robot.pose;
  sensor.z += kSensorHeight;
  return simulateScan(terrain, sensor, pattern);
}

// Highest E over the box's cells (the robot at the origin, heading +x: rows ahead).
float boxTop(const ElevationMapper& mapper) {
  const ElevationMap map = mapper.extract(RobotPose{});
  float top = -1e9f;
  for (double x = 3.5; x < 4.75; x += 0.5) {
    for (double y = -0.5; y <= 0.5; y += 0.5) {
      const int r = map.geometry.forwardToRow(x), c = map.geometry.leftToCol(y);
      if (map.observed(r, c)) top = std::max(top, map.elevation(r, c));
    }
  }
  return top;
}

TEST(Clearing, ARemovedBoxLeavesTheMapWithinNineScans) {
  ElevationMapper mapper(ElevationMapParams{});
  const Robot robot;
  for (std::uint32_t k = 0; k < 10; ++k)
    mapper.insertCloud(scan(withBox, robot, k), robot.pose, robot.sensor());
  ASSERT_NEAR(boxTop(mapper), 0.8, 0.1) << "the box is in the map";
  // Left may be the bottom voxel (0.2 m) of a column no ray crosses lower than 0.1 m above the
  // ground: this sensor cannot see it go.
  int scans = 0;
  while (boxTop(mapper) > 0.25 && scans < 20) {
    mapper.insertCloud(scan(flat, robot, 100 + scans), robot.pose, robot.sensor());
    ++scans;
  }
  // Ten hits clamp a voxel's log-odds at 3.5; a miss takes 0.41: nine scans (docs/costmap.md).
  EXPECT_LE(scans, 9) << "the box still stands " << boxTop(mapper) << " m high";
  EXPECT_LE(boxTop(mapper), 0.25);
}

TEST(Clearing, WithoutTheSensorOriginNothingIsCleared) {
  ElevationMapper mapper(ElevationMapParams{});
  const Robot robot;
  for (std::uint32_t k = 0; k < 10; ++k) mapper.insertCloud(scan(withBox, robot, k), robot.pose);
  for (std::uint32_t k = 0; k < 10; ++k) {
    const InsertStats s = mapper.insertCloud(scan(flat, robot, 100 + k), robot.pose);
    EXPECT_EQ(s.clearing_rays, 0u);
  }
  EXPECT_NEAR(boxTop(mapper), 0.8, 0.1) << "no origin, no rays: the box stays";
}

TEST(Clearing, OneGarbageScanIsGoneAfterAFewCleanOnes) {
  ElevationMapper mapper(ElevationMapParams{});
  const Robot robot;
  for (std::uint32_t k = 0; k < 5; ++k)
    mapper.insertCloud(scan(flat, robot, k), robot.pose, robot.sensor());
  // 400 points scattered over 3..10 m ahead, 0.4..1.5 m high (some above the sensor, floating:
  // rays to the ground pass beneath them).
  PointMatrix garbage(400, 3);
  std::uint32_t state = 12345;
  const auto uniform = [&state](double lo, double hi) {
    state = state * 1664525u + 1013904223u;
    return lo + (hi - lo) * (state >> 8) / double(1u << 24);
  };
  for (int i = 0; i < garbage.rows(); ++i) {
    garbage.row(i) << float(uniform(3.0, 10.0)), float(uniform(-3.0, 3.0)),
        float(uniform(0.4, 1.5));
  }
  mapper.insertCloud(garbage, robot.pose, robot.sensor());
  const auto worst = [&mapper]() {
    const ElevationMap map = mapper.extract(RobotPose{});
    float top = 0;
    for (int r = 0; r < map.geometry.size; ++r)
      for (int c = 0; c < map.geometry.size; ++c)
        if (map.observed(r, c)) top = std::max(top, map.elevation(r, c));
    return top;
  };
  ASSERT_GT(worst(), 0.3f) << "the garbage is in the map";
  for (std::uint32_t k = 0; k < 3; ++k)
    mapper.insertCloud(scan(flat, robot, 50 + k), robot.pose, robot.sensor());
  EXPECT_LT(worst(), 0.1f) << "three clean scans clear a voxel hit once";
}

TEST(Clearing, StaticTerrainIsNotEroded) {
  ElevationMapParams on, off;
  off.clearing_rays = 0;
  ElevationMapper cleared(on), kept(off);
  std::size_t rays = 0, voxels = 0;
  for (std::uint32_t k = 0; k < 20; ++k) {  // drives 8 m over the hills
    Robot robot;
    robot.pose = RobotPose{0.4 * k, 0.1 * k, hills(0.4 * k, 0.1 * k), 0.25};
    const PointMatrix cloud = scan(hills, robot, k);
    const InsertStats s = cleared.insertCloud(cloud, robot.pose, robot.sensor());
    kept.insertCloud(cloud, robot.pose, robot.sensor());
    rays += s.clearing_rays;
    voxels += s.voxels_cleared;
  }
  EXPECT_GT(rays, 15000u);
  const RobotPose at{0.4 * 19, 0.1 * 19, hills(0.4 * 19, 0.1 * 19), 0.25};
  const ElevationMap a = cleared.extract(at), b = kept.extract(at);
  ASSERT_EQ(a.observed.count(), b.observed.count()) << "no observed cell is lost";
  const float worst = (a.elevation - b.elevation).cwiseAbs().maxCoeff();
  EXPECT_LT(worst, 0.05f) << voxels << " voxels contradicted over 20 scans";
}

}  // namespace
}  // namespace terp_costmap_layer
