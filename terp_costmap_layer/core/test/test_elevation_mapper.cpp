#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "terp_costmap_layer/elevation_mapper.h"

namespace terp_costmap_layer {
namespace {

// A synthetic scene sampled on a 0.1 m lattice offset by 0.02 m (so no sample lies on a cell
// boundary of the 0.5 m grid): flat ground z = 0 over [-10, 10]^2, a 0.8 m box on
// x in [2.75, 4.25], y in [-0.75, 0.75] (three cells ahead of the robot at the origin), and a ramp
// z = 0.25 (x + 8.25) on x in [-8.25, -3.75], y in [3.75, 8.25]; both aligned to cell boundaries.
constexpr double kBoxTop = 0.8;

bool inBox(double x, double y) {
  return x > 2.75 && x < 4.25 && y > -0.75 && y < 0.75;
}
bool inRamp(double x, double y) {
  return x > -8.25 && x < -3.75 && y > 3.75 && y < 8.25;
}

PointMatrix scene(double radius = 1e9, double cx = 0, double cy = 0) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 200; ++i) {
    for (int j = 0; j < 200; ++j) {
      const double x = -10 + 0.02 + 0.1 * i, y = -10 + 0.02 + 0.1 * j;
      if (std::hypot(x - cx, y - cy) > radius) continue;
      double z = 0;
      if (inBox(x, y)) z = kBoxTop;
      if (inRamp(x, y)) z = 0.25 * (x + 8.25);
      pts.emplace_back(x, y, z);
    }
  }
  PointMatrix m(pts.size(), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) m.row(i) = pts[i];
  return m;
}

ElevationMapParams testParams() {
  ElevationMapParams p;  // 40 x 40 at 0.5 m
  // Voxels are binned into cells by their centres. With 5 cm voxels every cell boundary
  // (0.25 m + k 0.5 m) is a voxel boundary, so no voxel straddles two cells in these tests.
  p.octree_resolution = 0.05;
  p.voxel_leaf_size = 0.05;
  return p;
}

TEST(ElevationMapper, BoxesAndRampThroughOctoMap) {
  ElevationMapper mapper(testParams());
  const InsertStats stats = mapper.insertCloud(scene(), RobotPose{});
  EXPECT_EQ(stats.input_points, 40000u);
  EXPECT_EQ(stats.non_finite, 0u);
  EXPECT_GT(stats.after_voxel_filter, 30000u);
  const ElevationMap map = mapper.extract(RobotPose{});
  const GridGeometry& g = map.geometry;
  EXPECT_TRUE(map.observed.all());  // the scene covers the whole 20 m x 20 m grid
  for (int r = 0; r < g.size; ++r) {
    for (int c = 0; c < g.size; ++c) {
      const double x = g.rowToForward(r), y = g.colToLeft(c);
      const float e = map.elevation(r, c);
      if (inBox(x, y)) {
        EXPECT_NEAR(e, kBoxTop, 1e-5) << "box cell " << r << "," << c;  // highest point, exact
      } else if (inRamp(x, y)) {
        // max over the cell: the last sample before its far edge x + 0.25 (samples 0.1 m apart)
        EXPECT_NEAR(e, 0.25 * (x + 0.25 + 8.25), 0.026) << "ramp cell " << r << "," << c;
      } else {
        EXPECT_NEAR(e, 0.0f, 1e-6) << "ground cell " << r << "," << c;
      }
    }
  }
  // The box is three cells straight ahead: rows 14, 13, 12 (forward 3, 3.5, 4 m), columns 19-21.
  EXPECT_NEAR(map.elevation(13, 20), kBoxTop, 0.1);
  EXPECT_NEAR(map.elevation(15, 20), 0.0f, 1e-6);
}

TEST(ElevationMapper, GridIsHeadingAligned) {
  ElevationMapper mapper(testParams());
  mapper.insertCloud(scene(), RobotPose{});
  // Facing +y, the box (at +x in the world) is on the robot's right: left = -x.
  const ElevationMap map = mapper.extract(RobotPose{0, 0, 0, M_PI / 2});
  const GridGeometry& g = map.geometry;
  EXPECT_NEAR(map.elevation(g.forwardToRow(0.0), g.leftToCol(-3.5)), kBoxTop, 0.1);
  EXPECT_NEAR(map.elevation(g.forwardToRow(3.5), g.leftToCol(0.0)), 0.0f, 1e-6);
}

TEST(ElevationMapper, ExtractionWorkIsTheGridsColumnsWhereverTheRobotIs) {
  // extract() reads one summary per column under the grid; the column window follows the robot
  // as clouds come in (filling it at a new site costs the insertions, not the extraction).
  const ElevationMapParams params = testParams();
  ElevationMapper mapper(params);
  mapper.insertCloud(scene(), RobotPose{});
  const ElevationMap first = mapper.extract(RobotPose{});
  EXPECT_EQ(extractionWork(first), first.columns_read + first.leaves_visited);
  const auto window = static_cast<std::size_t>(params.windowColumns() * params.windowColumns());
  EXPECT_GT(first.columns_read, 0u);
  EXPECT_LE(first.columns_read, window);
  const RobotPose moved{0.2, 0.0, 0.0, 0.0};
  mapper.insertCloud(scene(), moved);
  EXPECT_EQ(extractionWork(mapper.extract(moved)), extractionWork(first));
  // Far away (a new episode's site), the same work.
  const RobotPose far{60.0, 0.0, 0.0, 0.0};
  PointMatrix there = scene();
  there.col(0).array() += 60.f;
  mapper.insertCloud(there, far);
  EXPECT_EQ(extractionWork(mapper.extract(far)), extractionWork(first));
}

TEST(ElevationMapper, ObservationsPersistWhileTheRobotMoves) {
  ElevationMapper mapper(testParams());
  // Frame 1 at the origin sees the scene within 6 m; frame 2 at (6, 0) sees only 2 m around it.
  mapper.insertCloud(scene(6.0), RobotPose{});
  const RobotPose moved{6.0, 0.0, 0.0, 0.0};
  mapper.insertCloud(scene(2.0, 6.0, 0.0), moved);
  const ElevationMap map = mapper.extract(moved);
  const GridGeometry& g = map.geometry;
  // The box, 2.25-3.25 m behind the new pose, comes from frame 1 and stays where it was.
  const int row = g.forwardToRow(3.5 - 6.0), col = g.leftToCol(0.0);
  EXPECT_TRUE(map.observed(row, col));
  EXPECT_NEAR(map.elevation(row, col), kBoxTop, 0.1);
  // 9 m ahead of the new pose (15 m in the world) was never seen: unobserved, filled.
  EXPECT_FALSE(map.observed(g.forwardToRow(9.0), col));
  // A cell seen only in frame 1 (world (-3, 0), 9 m behind) is observed too.
  EXPECT_TRUE(map.observed(g.forwardToRow(-9.0), col));
}

TEST(ElevationMapper, ColumnSpanIsTheHeightOfAFaceInsideOneColumn) {
  // Flat ground at z = 0 and, 3 m ahead and 3 m to the right,
  // a wall face inside one 5 cm column (x 3.00-3.05): points
  // every 0.05 m from 0.02 m down to -0.43 m, as a ditch's far wall returns them. The cell holding
  // it keeps its highest point (E 0.02, level) and the span of the column (0.45 m); the others a
  // span of 0, one point per column.
  PointMatrix cloud = scene();
  std::vector<Eigen::Vector3f> wall;
  for (int k = 0; k < 10; ++k) wall.emplace_back(3.02f, -2.98f, 0.02f - 0.05f * k);
  PointMatrix all(cloud.rows() + static_cast<Eigen::Index>(wall.size()), 3);
  all.topRows(cloud.rows()) = cloud;
  for (std::size_t i = 0; i < wall.size(); ++i) all.row(cloud.rows() + i) = wall[i];
  ElevationMapParams p = testParams();
  p.voxel_leaf_size = 0.01;  // one point per leaf: the voxel filter keeps them all
  ElevationMapper mapper(p);
  mapper.insertCloud(all, RobotPose{});
  const ElevationMap map = mapper.extract(RobotPose{});
  const GridGeometry& g = map.geometry;
  const int row = g.forwardToRow(3.02), col = g.leftToCol(-2.98);
  ASSERT_EQ(map.column_span.rows(), g.size);
  EXPECT_NEAR(map.column_span(row, col), 0.45f, 1e-5);
  EXPECT_NEAR(map.elevation(row, col), 0.02f, 1e-6);
  EXPECT_EQ((map.column_span.array() > 0).count(), 1);
  const ElevationMap walk = mapper.extractReference(RobotPose{});
  EXPECT_TRUE((walk.column_span.array() == map.column_span.array()).all());
  // The face's lower half again: its voxels were occupied and keep their highest and lowest.
  mapper.insertCloud(all.bottomRows(5), RobotPose{});
  EXPECT_NEAR(mapper.extract(RobotPose{}).column_span(row, col), 0.45f, 1e-5);
}

TEST(ElevationMapper, ElevationIsRelativeToTheGroundBelowTheRobot) {
  ElevationMapParams p = testParams();
  p.robot_frame_height = 0.3;  // pose frame 0.3 m above the ground
  ElevationMapper mapper(p);
  PointMatrix cloud = scene();
  cloud.col(2).array() += 2.0f;  // the whole scene 2 m higher
  const RobotPose pose{0, 0, 2.3, 0};
  mapper.insertCloud(cloud, pose);
  const ElevationMap map = mapper.extract(pose);
  EXPECT_DOUBLE_EQ(map.reference_z, 2.0);
  EXPECT_NEAR(map.elevation(20, 20), 0.0f, 1e-6);
  EXPECT_NEAR(map.elevation(13, 20), kBoxTop, 1e-5);
}

TEST(ElevationMapper, NonFinitePointsAreDroppedAndCounted) {
  ElevationMapper mapper(testParams());
  PointMatrix cloud = scene();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  cloud(0, 0) = nan;
  cloud(1, 1) = nan;
  cloud(2, 2) = nan;
  cloud(3, 0) = inf;
  cloud(4, 2) = -inf;
  const InsertStats stats = mapper.insertCloud(cloud, RobotPose{});
  EXPECT_EQ(stats.non_finite, 5u);
  const ElevationMap map = mapper.extract(RobotPose{});
  EXPECT_TRUE(map.elevation.allFinite());
  EXPECT_NEAR(map.elevation(13, 20), kBoxTop, 0.1);
}

TEST(ElevationMapper, OutOfLimitsAndSelfPointsAreDroppedAndCounted) {
  ElevationMapParams p = testParams();
  p.self_filter_radius = 0.6;
  ElevationMapper mapper(p);
  PointMatrix cloud(4, 3);
  cloud << 0.2f, 0.1f, 0.5f,  // on the robot body
      5.0f, 5.0f, 9.0f,       // 9 m up: above max_relative_z
      5.0f, 5.0f, -7.0f,      // below min_relative_z
      3.0f, 0.0f, 0.4f;       // kept
  const InsertStats stats = mapper.insertCloud(cloud, RobotPose{});
  EXPECT_EQ(stats.self_filtered, 1u);
  EXPECT_EQ(stats.out_of_limits, 2u);
  EXPECT_EQ(stats.after_voxel_filter, 1u);
  const ElevationMap map = mapper.extract(RobotPose{});
  EXPECT_EQ(map.observed.count(), 1);
  EXPECT_TRUE(map.elevation.isApproxToConstant(map.elevation(14, 20)));  // NN fill from one cell
}

TEST(ElevationMapper, EmptyCloudGivesAnAllUnobservedFlatMap) {
  ElevationMapper mapper(testParams());
  const InsertStats stats = mapper.insertCloud(PointMatrix(0, 3), RobotPose{});
  EXPECT_EQ(stats.input_points, 0u);
  const ElevationMap map = mapper.extract(RobotPose{});
  EXPECT_EQ(map.elevation.rows(), 40);
  EXPECT_FALSE(map.observed.any());
  EXPECT_TRUE(map.elevation.isZero());
}

TEST(ElevationMapper, FarRegionsAreForgotten) {
  ElevationMapParams p = testParams();
  p.keep_radius = 20.0;
  ElevationMapper mapper(p);
  mapper.insertCloud(scene(), RobotPose{});
  const std::size_t before = mapper.numLeaves();
  EXPECT_GT(before, 30000u);
  const RobotPose far{200.0, 0.0, 0.0, 0.0};
  PointMatrix one(1, 3);
  one << 201.0f, 0.0f, 0.0f;
  mapper.insertCloud(one, far);
  EXPECT_LT(mapper.numLeaves(), 10u) << "the scene 200 m away should be deleted";
  EXPECT_FALSE(mapper.extract(RobotPose{}).observed.any());
}

// The stall a random sequence found: a cloud inserted with the robot beyond keep_radius is
// forgotten at once, which emptied the tree but kept a childless root; OctoMap then took that
// root for a pruned node and the next update expanded it into occupied leaves of half the map's
// size, whose columns extract() deposited one by one (about 60 s). The map must instead hold
// just the new voxel.
TEST(ElevationMapper, ForgettingEverythingLeavesAnEmptyTree) {
  ElevationMapper mapper(ElevationMapParams{});
  PointMatrix near_origin(3, 3);
  near_origin << 0.001f, 0.002f, 0.003f, 0.0f, 0.001f, 0.0f, 0.002f, 0.0f, 0.001f;
  mapper.insertCloud(near_origin, RobotPose{-5.8, 40.0, 0.57, -6.26});
  EXPECT_EQ(mapper.numLeaves(), 0u);
  EXPECT_EQ(mapper.extract(RobotPose{-2.66, 1.78, -0.06, -5.52}).leaves_visited, 0u);
  mapper.insertCloud(PointMatrix::Zero(1, 3), RobotPose{0.63, 0.18, 0.10, -1.85});
  EXPECT_EQ(mapper.numLeaves(), 1u);
  const RobotPose pose{0.99, -4.71, -0.04, -1.04};
  const ElevationMap walk = mapper.extractReference(pose);
  EXPECT_EQ(walk.leaves_visited, 1u) << "a walk of the tree meets the one voxel";
  EXPECT_EQ(walk.merged_leaves, 0u);
  const ElevationMap map = mapper.extract(pose);
  EXPECT_LE(map.leaves_visited, 1u) << "moving the window re-reads at most that voxel";
  EXPECT_EQ(map.merged_leaves, 0u);
  EXPECT_EQ(map.observed.count(), 1);
}

TEST(ElevationMapper, PclCloudAndMatrixGiveTheSameMap) {
  const PointMatrix m = scene(8.0);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (Eigen::Index i = 0; i < m.rows(); ++i) cloud.push_back({m(i, 0), m(i, 1), m(i, 2)});
  ElevationMapper a(testParams()), b(testParams());
  a.insertCloud(m, RobotPose{});
  b.insertCloud(cloud, RobotPose{});
  EXPECT_EQ(a.extract(RobotPose{}).elevation, b.extract(RobotPose{}).elevation);
}

TEST(ElevationMapper, NonFinitePoseIsRejected) {
  ElevationMapper mapper(testParams());
  const RobotPose bad{std::nan(""), 0, 0, 0};
  EXPECT_THROW(mapper.insertCloud(scene(1.0), bad), std::invalid_argument);
  EXPECT_THROW(mapper.extract(bad), std::invalid_argument);
}

TEST(ElevationMapper, PosesBeyondTheOctoMapsRangeAreRefusedSayingWhy) {
  ElevationMapper mapper(ElevationMapParams{});  // 0.2 m voxels: +-6553.6 m
  const PointMatrix one = PointMatrix::Zero(1, 3);
  EXPECT_NO_THROW(mapper.insertCloud(one, RobotPose{6500.0, -6500.0, 0.0, 0.0}));
  EXPECT_NO_THROW(mapper.extract(RobotPose{6500.0, -6500.0, 0.0, 0.0}));
  for (const RobotPose& far : {RobotPose{1e12, 0.0, 0.0, 0.0}, RobotPose{0.0, -6545.0, 0.0, 0.0},
                               RobotPose{0.0, 0.0, 6550.0, 0.0}}) {
    try {
      mapper.insertCloud(one, far);
      ADD_FAILURE() << "a pose at " << far.x << ", " << far.y << ", " << far.z << " was taken";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("beyond what the OctoMap represents"), std::string::npos)
          << e.what();
    }
    EXPECT_THROW(mapper.extract(far), std::invalid_argument);
  }
}

TEST(ElevationMapper, InvalidParametersAreRejected) {
  ElevationMapParams p;
  p.grid_size = 7;
  EXPECT_THROW(ElevationMapper{p}, ParameterError);
}

}  // namespace
}  // namespace terp_costmap_layer
