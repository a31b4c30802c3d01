// The mapper's column window (extract()) against the tree walk it replaced
// (extractReference()) on random sequences of scans, jumps, clearing and forgetting, and its
// voxel filter against PCL's VoxelGrid.
#include <gtest/gtest.h>
#include <pcl/filters/voxel_grid.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "terp_costmap_layer/elevation_mapper.h"
#include "terp_costmap_layer/scan_simulator.h"
#include "terp_costmap_layer/voxel_filter.h"

namespace terp_costmap_layer {
namespace {

double hills(double x, double y) {
  return 1.2 * std::sin(0.25 * x) * std::cos(0.2 * y) + 0.3 * std::cos(0.8 * x + 0.4 * y);
}

// Hills with posts that come and go (seeded), so that clearing frees, lowers and keeps voxels.
struct Scene {
  std::uint32_t posts = 0;  // a bit per post
  double operator()(double x, double y) const {
    double z = hills(x, y);
    for (int k = 0; k < 12; ++k) {
      if (!(posts >> k & 1u)) continue;
      const double px = -12.0 + 5.0 * (k % 6), py = (k < 6 ? -3.0 : 3.0);
      if (std::abs(x - px) < 0.6 && std::abs(y - py) < 0.6) z += 0.4 + 0.15 * k;
    }
    return z;
  }
};

void expectSameMap(const ElevationMapper& mapper, const RobotPose& pose, int step) {
  const ElevationMap fast = mapper.extract(pose), walk = mapper.extractReference(pose);
  ASSERT_EQ(fast.observed.count(), walk.observed.count()) << "step " << step;
  ASSERT_TRUE((fast.observed.array() == walk.observed.array()).all()) << "step " << step;
  // Bit-identical: both take the same voxels' highest points, minus the same reference.
  ASSERT_TRUE((fast.elevation.array() == walk.elevation.array()).all())
      << "step " << step << ": max difference "
      << (fast.elevation - walk.elevation).cwiseAbs().maxCoeff();
  ASSERT_TRUE((fast.column_span.array() == walk.column_span.array()).all())
      << "step " << step << ": max difference "
      << (fast.column_span - walk.column_span).cwiseAbs().maxCoeff();
  EXPECT_EQ(fast.merged_leaves, 0u);
  EXPECT_LE(fast.columns_read, static_cast<std::size_t>(mapper.params().windowColumns()) *
                                   mapper.params().windowColumns());
}

class RandomSequences : public ::testing::TestWithParam<int> {};

TEST_P(RandomSequences, ColumnWindowEqualsTheTreeWalk) {
  std::mt19937 rng(static_cast<std::uint32_t>(GetParam()));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ElevationMapParams p;
  p.keep_radius = 16.0;  // forgetting reaches into the window's corners
  if (GetParam() % 2) {
    p.grid_size = 24;
    p.resolution = 0.25;
    p.octree_resolution = 0.125;
    p.voxel_leaf_size = 0.07;
    p.keep_radius = 6.0;
  }
  ElevationMapper mapper(p);
  Scene scene;
  RobotPose pose{0, 0, hills(0, 0), 0};
  ScanPattern pattern;
  pattern.azimuth_samples = 240;
  pattern.range_noise = 0.02;
  for (int step = 0; step < 40; ++step) {
    const double u = unit(rng);
    if (u < 0.1) {  // a localisation jump, sometimes beyond keep_radius
      pose.x += (unit(rng) - 0.5) * 60.0;
      pose.y += (unit(rng) - 0.5) * 60.0;
    } else {  // driving, any heading
      pose.yaw += (unit(rng) - 0.5) * 1.5;
      pose.x += 0.6 * std::cos(pose.yaw);
      pose.y += 0.6 * std::sin(pose.yaw);
    }
    pose.z = hills(pose.x, pose.y) + (unit(rng) < 0.1 ? 6.0 : 0.0);  // sometimes off the band
    if (unit(rng) < 0.2) scene.posts = static_cast<std::uint32_t>(rng());
    RobotPose sensor = pose;
    sensor.z = hills(pose.x, pose.y) + 0.6;
    pattern.seed = static_cast<std::uint32_t>(step);
    PointMatrix cloud = simulateScan(scene, sensor, pattern);
    if (unit(rng) < 0.2) {  // garbage: points at the origin, floating points
      for (Eigen::Index i = 0; i < cloud.rows(); i += 7) {
        cloud.row(i) = unit(rng) < 0.5 ? Eigen::RowVector3f::Zero()
                                       : Eigen::RowVector3f(float(pose.x + 4 * unit(rng)),
                                                            float(pose.y), float(sensor.z + 1));
      }
    }
    if (unit(rng) < 0.8) {
      mapper.insertCloud(cloud, pose, Eigen::Vector3d(sensor.x, sensor.y, sensor.z));
    } else {
      mapper.insertCloud(cloud, pose);
    }
    expectSameMap(mapper, pose, step);
    if (HasFatalFailure()) return;
    // Read from elsewhere too: a pose the window has to move to.
    RobotPose other = pose;
    other.x += (unit(rng) - 0.5) * 10.0;
    other.yaw = unit(rng) * 6.3;
    expectSameMap(mapper, other, step);
    if (HasFatalFailure()) return;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, RandomSequences, ::testing::Range(0, 4));

TEST(ColumnWindow, ReadingNeedsNoTreeWalkInSteadyState) {
  ElevationMapper mapper(ElevationMapParams{});
  ScanPattern pattern;
  pattern.azimuth_samples = 600;
  std::size_t last_walk = 0, last_read = 0;
  for (int k = 0; k < 12; ++k) {
    const RobotPose pose{0.4 * k, 0.0, hills(0.4 * k, 0.0), 0.0};
    RobotPose sensor = pose;
    sensor.z += 0.6;
    pattern.seed = static_cast<std::uint32_t>(k);
    const InsertStats s = mapper.insertCloud(simulateScan(hills, sensor, pattern), pose);
    const ElevationMap map = mapper.extract(pose);
    last_walk = s.leaves_read + map.leaves_visited;
    last_read = map.columns_read;
  }
  const ElevationMap walk = mapper.extractReference(RobotPose{0.4 * 11, 0, hills(4.4, 0), 0});
  // Moving 0.4 m re-reads two rows of columns (plus the ones the step forgot), not the map.
  EXPECT_LT(last_walk, walk.leaves_visited / 10) << "of " << walk.leaves_visited;
  EXPECT_GT(last_read, 0u);
}

std::vector<Eigen::Vector3f> sorted(std::vector<Eigen::Vector3f> v) {
  std::sort(v.begin(), v.end(), [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  return v;
}

TEST(VoxelCentroidFilter, SameLeavesAndCentroidsAsPclVoxelGrid) {
  std::mt19937 rng(7);
  for (const float leaf : {0.1f, 0.05f, 0.3f}) {
    // A LiDAR-like ordered scan plus random points, some on leaf boundaries and negative.
    ScanPattern pattern;
    pattern.azimuth_samples = 500;
    std::vector<Eigen::Vector3f> points;
    const PointMatrix scan = simulateScan(hills, RobotPose{1.3, -2.1, 1.5, 0.4}, pattern);
    for (Eigen::Index i = 0; i < scan.rows(); ++i) points.emplace_back(scan.row(i).transpose());
    std::uniform_real_distribution<float> u(-5.0f, 5.0f);
    for (int i = 0; i < 3000; ++i) points.emplace_back(u(rng), u(rng), u(rng) * 0.2f);
    for (int i = 0; i < 50; ++i) points.emplace_back(leaf * float(i - 25), 0.0f, -leaf);

    auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    for (const auto& p : points) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    grid.setLeafSize(leaf, leaf, leaf);
    grid.setInputCloud(cloud);
    pcl::PointCloud<pcl::PointXYZ> out;
    grid.filter(out);
    std::vector<Eigen::Vector3f> pcl_centroids;
    for (const auto& p : out) pcl_centroids.emplace_back(p.x, p.y, p.z);

    VoxelCentroidFilter filter(leaf);
    const std::vector<Eigen::Vector3f> ours = sorted(filter.filter(points));
    pcl_centroids = sorted(pcl_centroids);
    ASSERT_EQ(ours.size(), pcl_centroids.size()) << "leaf " << leaf;
    float worst = 0;
    for (std::size_t i = 0; i < ours.size(); ++i) {
      worst = std::max(worst, (ours[i] - pcl_centroids[i]).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 2e-6f) << "leaf " << leaf << ": float rounding only";
  }
}

TEST(VoxelCentroidFilter, FarApartPointsAreStillDownsampled) {
  // PCL gives up (returns the input) when the bounding box holds more than 2^31 leaves.
  VoxelCentroidFilter filter(0.1f);
  const std::vector<Eigen::Vector3f> points = {
      {0.01f, 0.01f, 0.01f}, {0.02f, 0.03f, 0.04f}, {5000.0f, -5000.0f, 3.0f}};
  const std::vector<Eigen::Vector3f> out = sorted(filter.filter(points));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].x(), 0.015f, 1e-6f);
  EXPECT_NEAR(out[0].z(), 0.025f, 1e-6f);
  EXPECT_FLOAT_EQ(out[1].x(), 5000.0f);
  EXPECT_TRUE(filter.filter({}).empty());
  EXPECT_THROW(VoxelCentroidFilter(0.0f), std::invalid_argument);
}

}  // namespace
}  // namespace terp_costmap_layer
