// What moves is not terrain (motion_tracker.h): the band's clusters, their tracks, and the
// chain's cost-map while a cylinder walks past a wall.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "terp_costmap_layer/elevation_mapper.h"
#include "terp_costmap_layer/motion_tracker.h"
#include "terp_costmap_layer/scan_simulator.h"
#include "terp_costmap_layer/terrain_costmap.h"

namespace terp_costmap_layer {
namespace {

constexpr double kSensorHeight = 0.6;  // [m] above the ground, as the simulated VLP-16
constexpr double kPeriod = 0.1;        // [s] between clouds (10 Hz)

int key(double v) {
  return static_cast<int>(std::floor(v / 0.2));
}

// A vertical cylinder's surface points, radius r, from the ground to height h, on flat ground
// sampled around it.
std::vector<Eigen::Vector3f> cylinderOnGround(double cx, double cy, double r = 0.3,
                                              double h = 1.0) {
  std::vector<Eigen::Vector3f> points;
  for (double x = cx - 2.0; x <= cx + 2.0; x += 0.1) {
    for (double y = cy - 2.0; y <= cy + 2.0; y += 0.1) {
      if (std::hypot(x - cx, y - cy) > r) points.emplace_back(x, y, 0.0f);
    }
  }
  for (int a = 0; a < 24; ++a) {
    for (double z = 0.0; z <= h; z += 0.1) {
      const double t = 2.0 * M_PI * a / 24;
      points.emplace_back(cx + r * std::cos(t), cy + r * std::sin(t), z);
    }
  }
  return points;
}

TEST(BandClusters, ACylinderOnFlatGroundIsOneClusterAndTheGroundNone) {
  const std::vector<BandCluster> clusters =
      bandClusters(cylinderOnGround(2.0, 1.0), ElevationMapParams{}, key);
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_NEAR(clusters[0].centroid.x(), 2.0, 0.02);
  EXPECT_NEAR(clusters[0].centroid.y(), 1.0, 0.02);
  EXPECT_NEAR(clusters[0].size(), 0.6 * std::sqrt(2.0), 0.05);
  // Its footprint: the columns of its points and their neighbours, sorted, each once.
  const auto& f = clusters[0].footprint;
  EXPECT_TRUE(std::is_sorted(f.begin(), f.end()));
  EXPECT_EQ(std::adjacent_find(f.begin(), f.end()), f.end());
  EXPECT_TRUE(std::binary_search(f.begin(), f.end(), ColumnKey{key(2.3), key(1.0)}));
  EXPECT_FALSE(std::binary_search(f.begin(), f.end(), ColumnKey{key(3.0), key(1.0)}));
}

TEST(BandClusters, GentleSlopesAndLowStonesAreNotInTheBand) {
  std::vector<Eigen::Vector3f> slope, stones;
  for (double x = 0; x <= 10; x += 0.1) {
    for (double y = -5; y <= 5; y += 0.1) {
      slope.emplace_back(x, y, 0.15 * x);  // 8.5 deg: 0.15 m over the 1 m a block spans
      stones.emplace_back(x, y, std::hypot(x - 6, y) < 0.3 ? 0.25 : 0.0);  // below band_min
    }
  }
  EXPECT_TRUE(bandClusters(slope, ElevationMapParams{}, key).empty());
  EXPECT_TRUE(bandClusters(stones, ElevationMapParams{}, key).empty());
}

TEST(BandClusters, PointsFartherApartThanTheGapAreTwoClusters) {
  std::vector<Eigen::Vector3f> points = cylinderOnGround(0.0, 0.0, 0.2);
  const std::vector<Eigen::Vector3f> other = cylinderOnGround(0.0, 1.0, 0.2);  // 0.6 m apart
  points.insert(points.end(), other.begin(), other.end());
  EXPECT_EQ(bandClusters(points, ElevationMapParams{}, key).size(), 2u);
  ElevationMapParams wide;
  wide.motion_cluster_gap = 0.8;
  EXPECT_EQ(bandClusters(points, wide, key).size(), 1u);
}

BandCluster clusterAt(double x, double y, double half = 0.3) {
  BandCluster c;
  c.centroid = {x, y};
  c.box.extend(Eigen::Vector2d(x - half, y - half));
  c.box.extend(Eigen::Vector2d(x + half, y + half));
  c.points = 20;
  for (int kx = key(x - half) - 1; kx <= key(x + half) + 1; ++kx) {
    for (int ky = key(y - half) - 1; ky <= key(y + half) + 1; ++ky) c.footprint.push_back({kx, ky});
  }
  return c;
}

bool movingAt(const MotionTracker& tracker, std::size_t i = 0) {
  return tracker.tracks().size() > i && tracker.tracks()[i].moving;
}

TEST(MotionTracker, ATravellingClusterMovesAndReleasesTheColumnsItLeft) {
  MotionTracker tracker{ElevationMapParams{}};
  int first_moving = -1;
  for (int k = 0; k < 20; ++k) {  // 0.5 m/s along +y
    tracker.update({clusterAt(3.0, 0.05 * k)}, k * kPeriod);
    if (first_moving < 0 && movingAt(tracker)) first_moving = k;
  }
  // 0.4 m of travel at 0.05 m per cloud: the ninth cloud after the first.
  EXPECT_EQ(first_moving, 8);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_NEAR(tracker.tracks()[0].velocity.y(), 0.5, 1e-9);
  EXPECT_NEAR(tracker.tracks()[0].velocity.x(), 0.0, 1e-9);
  EXPECT_FALSE(tracker.tracks()[0].confirmed) << "the mapper confirms, with the rays' evidence";
  // What it left in the last motion_trail_time (3 s: all of it) is released, where it stands
  // now is not; once.
  const std::vector<ColumnKey> gone = tracker.release(0);
  EXPECT_TRUE(std::binary_search(gone.begin(), gone.end(), ColumnKey{key(3.0), key(-0.3)}));
  for (const ColumnKey& c : clusterAt(3.0, 0.05 * 19).footprint) {
    EXPECT_FALSE(std::binary_search(gone.begin(), gone.end(), c))
        << c.kx << ", " << c.ky << " is where it stands";
  }
  EXPECT_TRUE(tracker.release(0).empty());
}

TEST(MotionTracker, AStaticClusterThatJittersNeverMoves) {
  MotionTracker tracker{ElevationMapParams{}};
  for (int k = 0; k < 100; ++k) {
    const double jitter = 0.15 * std::sin(1.7 * k);  // +-15 cm from one cloud to the next
    tracker.update({clusterAt(3.0 + jitter, 1.0 - jitter)}, k * kPeriod);
    ASSERT_EQ(tracker.tracks().size(), 1u);
    EXPECT_FALSE(tracker.tracks()[0].moving) << "cloud " << k;
  }
}

TEST(MotionTracker, AClusterJumpingFasterThanMaxSpeedNeverMoves) {
  ElevationMapParams p;
  p.motion_max_speed = 1.0;
  MotionTracker tracker{p};
  for (int k = 0; k < 30; ++k) {  // 1.5 m/s: within the gate (max speed x 0.1 s + the gap)
    tracker.update({clusterAt(3.0, 0.15 * k)}, k * kPeriod);
    ASSERT_EQ(tracker.tracks().size(), 1u) << "followed";
    EXPECT_FALSE(tracker.tracks()[0].moving) << "cloud " << k;
  }
}

TEST(MotionTracker, ClustersLargerThanMaxSizeAreNotTrackedAndTheirColumnsAreKept) {
  // A wall 3 m long, 0.2 m thick, at x = 3.2-3.4 m: a static, large cluster.
  BandCluster wall;
  wall.box.extend(Eigen::Vector2d(3.2, -1.5));
  wall.box.extend(Eigen::Vector2d(3.4, 1.5));
  wall.centroid = wall.box.center();
  wall.points = 300;
  for (int kx = key(3.2) - 1; kx <= key(3.4) + 1; ++kx) {
    for (int ky = key(-1.5) - 1; ky <= key(1.5) + 1; ++ky) wall.footprint.push_back({kx, ky});
  }
  MotionTracker tracker{ElevationMapParams{}};
  std::vector<ColumnKey> released;
  for (int k = 0; k < 30; ++k) {  // a mover walks along it, its columns overlapping the wall's
    tracker.update({clusterAt(3.0, -1.0 + 0.05 * k), wall}, k * kPeriod);
    const std::vector<ColumnKey> out = tracker.release(0);
    released.insert(released.end(), out.begin(), out.end());
  }
  EXPECT_EQ(tracker.tracks().size(), 1u) << "only the mover is tracked";
  EXPECT_FALSE(released.empty());
  for (const ColumnKey& c : released) {
    EXPECT_FALSE(std::binary_search(wall.footprint.begin(), wall.footprint.end(), c))
        << "the wall's column " << c.kx << ", " << c.ky << " was released";
  }
}

TEST(MotionTracker, TimeGoingBackEndsEveryTrack) {
  MotionTracker tracker{ElevationMapParams{}};
  for (int k = 0; k < 12; ++k) tracker.update({clusterAt(3.0, 0.05 * k)}, 10.0 + k * kPeriod);
  ASSERT_TRUE(movingAt(tracker));
  tracker.update({clusterAt(3.0, 0.0)}, 0.0);  // a new episode
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_FALSE(movingAt(tracker));
  EXPECT_TRUE(tracker.leftBy(0).empty());
}

TEST(MotionTracker, ATrackUnseenForLongerThanTheLostTimeEnds) {
  MotionTracker tracker{ElevationMapParams{}};
  tracker.update({clusterAt(3.0, 0.0)}, 0.0);
  tracker.update({}, 0.3);
  EXPECT_EQ(tracker.tracks().size(), 1u);
  tracker.update({}, 0.3 + MotionTracker::kLostTime);
  EXPECT_TRUE(tracker.tracks().empty());
}

// Flat ground, a wall 1 m high 7-7.3 m ahead (|y| < 3 m) and a cylinder (0.3 m radius, 1 m
// high) walking across at x = 5 m; the robot stands at the origin facing +x, its VLP-16 0.6 m up.
struct CrossingScene {
  double speed = 0.5;  // [m/s]
  double y0 = -4.0;    // [m] the cylinder's start
  double cylinderY(int k) const { return y0 + speed * kPeriod * k; }
  HeightField at(int k) const {
    const double cy = cylinderY(k);
    return [cy](double x, double y) {
      if (x > 7.0 && x < 7.3 && std::abs(y) < 3.0) return 1.0;
      return std::hypot(x - 5.0, y - cy) < 0.3 ? 1.0 : 0.0;
    };
  }
};

// What walkPast() counted over the clouds.
struct WalkPast {
  int moving_since = -1;                ///< the first cloud its track moved at (-1: never)
  std::size_t wall_cells = 0;           ///< the wall's lethal cells before the cylinder passed it
  std::size_t wall_lost = 0;            ///< (cloud, wall cell) pairs not lethal
  std::size_t trail_cells = 0;          ///< (cloud, trail cell) pairs checked
  std::size_t trail_lethal = 0;         ///< of those, lethal in the frame
  std::size_t trail_lethal_memory = 0;  ///< and in the memory
  std::string first_lethal;             ///< where the first was
};

// Runs the scene through the chain and counts, every cloud: the wall's cells that are not
// lethal; and the cells of the cylinder's rows that should be free: those its edge left more than
// a second ago, beyond the cell its edge lies in and the two the step rule marks beside any step
// (stepCells()), from `check_from` on (the cloud its track moved at, if it never did).
WalkPast walkPast(const CrossingScene& scene, int clouds, const TerrainCostmapParams& p,
                  int check_from = -1) {
  TerrainCostmap costmap(p);
  ScanPattern pattern;
  pattern.azimuth_samples = 900;
  pattern.range_noise = 0.015;
  const RobotPose pose{0, 0, 0, 0};
  WalkPast out;
  std::vector<Eigen::Vector2d> wall;
  for (int k = 0; k < clouds; ++k) {
    pattern.seed = static_cast<std::uint32_t>(k);
    const PointMatrix cloud = simulateScan(scene.at(k), RobotPose{0, 0, kSensorHeight, 0}, pattern);
    const InsertStats stats =
        costmap.addCloud(cloud, pose, Eigen::Vector3d(0, 0, kSensorHeight), k * kPeriod);
    if (out.moving_since < 0 && stats.moving_tracks > 0) out.moving_since = k;
    const TerrainFrame f = costmap.compute(pose);
    const GridGeometry& g = f.elevation.geometry;
    if (k == 0) {  // before the cylinder passes in front of it
      for (const double x : {7.0, 7.5}) {
        for (double y = -3.0; y <= 3.0; y += 0.5) {
          if (f.cost.lethal(g.forwardToRow(x), g.leftToCol(y))) wall.emplace_back(x, y);
        }
      }
      out.wall_cells = wall.size();
    }
    for (const Eigen::Vector2d& w : wall) {
      out.wall_lost += !f.cost.lethal(g.forwardToRow(w.x()), g.leftToCol(w.y()));
    }
    const int from = out.moving_since >= 0 ? out.moving_since : check_from;
    if (from < 0 || k < from) continue;
    const double behind = std::max(scene.speed * 1.0, 3 * g.resolution);
    const double free_below = scene.cylinderY(k) - 0.3 - behind;
    const double trail_start = scene.cylinderY(from) - 0.3 - behind;
    const TerrainMemory& memory = *costmap.memory();
    for (int c = 0; c < g.size; ++c) {
      const double y = g.colToLeft(c);  // the cell's centre
      if (y + 0.5 * g.resolution > free_below || y < trail_start) continue;
      for (const double x : {4.5, 5.0, 5.5}) {
        ++out.trail_cells;
        const bool lethal = f.cost.lethal(g.forwardToRow(x), c);
        const Eigen::Vector2d at(x, y), eps(0.01, 0.01);
        const bool remembered = memory.window(Eigen::AlignedBox2d(at - eps, at + eps)).lethal(0, 0);
        out.trail_lethal += lethal;
        out.trail_lethal_memory += remembered;
        if ((lethal || remembered) && out.first_lethal.empty()) {
          std::ostringstream s;
          s << "(" << x << ", " << y << ") m at cloud " << k << ", the cylinder at "
            << scene.cylinderY(k) << " m" << (lethal ? "" : " (in the memory)");
          out.first_lethal = s.str();
        }
      }
    }
  }
  return out;
}

TEST(MovingObstacles, AWallStaysLethalWhileACylinderWalksPastAndItsTrailIsFreeWithinOneSecond) {
  const WalkPast w = walkPast(CrossingScene{}, 120, TerrainCostmapParams{});
  // 0.4 m of travel at 0.5 m/s: within a second of the first sight.
  EXPECT_GE(w.moving_since, 0);
  EXPECT_LE(w.moving_since, 12);
  EXPECT_GE(w.wall_cells, 10u);
  EXPECT_EQ(w.wall_lost, 0u);
  EXPECT_GT(w.trail_cells, 500u);
  EXPECT_EQ(w.trail_lethal, 0u) << "first: " << w.first_lethal;
  EXPECT_EQ(w.trail_lethal_memory, 0u) << "first: " << w.first_lethal;
}

TEST(MovingObstacles, ASlowWalkerToo) {
  CrossingScene slow;
  slow.speed = 0.2;  // the slowest the simulation's obstacles walk
  slow.y0 = -3.0;
  const WalkPast w = walkPast(slow, 150, TerrainCostmapParams{});
  EXPECT_GE(w.moving_since, 0);
  EXPECT_LE(w.moving_since, 25);
  EXPECT_EQ(w.wall_lost, 0u);
  EXPECT_GT(w.trail_cells, 300u);
  EXPECT_EQ(w.trail_lethal, 0u) << "first: " << w.first_lethal;
  EXPECT_EQ(w.trail_lethal_memory, 0u) << "first: " << w.first_lethal;
}

TEST(MovingObstacles, WithoutMotionTrackingTheTrailStaysLethal) {
  TerrainCostmapParams off;
  off.elevation.motion_min_travel = 0.0;
  const WalkPast w = walkPast(CrossingScene{}, 120, off, 10);
  EXPECT_EQ(w.moving_since, -1);
  EXPECT_EQ(w.wall_lost, 0u);
  // Clearing takes the cylinder's upper voxels, not its lowest: steps behind it (with tracking,
  // none of these cells is lethal).
  EXPECT_GT(w.trail_lethal, w.trail_cells / 20) << w.trail_lethal << " of " << w.trail_cells;
  EXPECT_GT(w.trail_lethal_memory, w.trail_cells / 20)
      << w.trail_lethal_memory << " of " << w.trail_cells;
}

double hills(double x, double y) {
  return 1.2 * std::sin(0.25 * x) * std::cos(0.2 * y) + 0.3 * std::cos(0.8 * x + 0.4 * y);
}

TEST(MovingObstacles, DrivingOverStaticHillsForgetsNothing) {
  ElevationMapper tracked(ElevationMapParams{}), untracked(ElevationMapParams{});
  ScanPattern pattern;
  pattern.azimuth_samples = 900;
  pattern.range_noise = 0.015;
  std::size_t clusters = 0, forgotten = 0;
  RobotPose at;
  for (int k = 0; k < 40; ++k) {  // 8 m over the hills at 2 m/s, turning a little
    at = RobotPose{0.2 * k, 0.05 * k, hills(0.2 * k, 0.05 * k), 0.25 + 0.02 * k};
    pattern.seed = static_cast<std::uint32_t>(k);
    RobotPose sensor = at;
    sensor.z += kSensorHeight;
    const PointMatrix cloud = simulateScan(hills, sensor, pattern);
    const Eigen::Vector3d origin(sensor.x, sensor.y, sensor.z);
    const InsertStats s = tracked.insertCloud(cloud, at, origin, k * kPeriod);
    untracked.insertCloud(cloud, at, origin);
    clusters += s.motion_clusters;
    forgotten += s.columns_forgotten;
  }
  EXPECT_GT(clusters, 0u) << "the hills' steeper flanks reach into the band";
  EXPECT_EQ(forgotten, 0u);
  const ElevationMap a = tracked.extract(at), b = untracked.extract(at);
  EXPECT_EQ(a.observed.count(), b.observed.count());
  EXPECT_LT((a.elevation - b.elevation).cwiseAbs().maxCoeff(), 1e-6f);
}

}  // namespace
}  // namespace terp_costmap_layer
