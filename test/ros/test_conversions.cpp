// The planner's ROS conversions (planner_conversions.h) without a ROS master: what each cell value
// of costmap_2d and of an OccupancyGrid becomes for the planner core. Unknown space is never free.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "terp_local_planner/planner_conversions.h"
#include "terp_local_planner/scan_obstacles.h"

namespace terp_local_planner {
namespace {

TEST(FromCostmapValues, UnknownInscribedAndLethalAreLethalTheRestScalesOntoTheCost) {
  // costmap_2d's contract: 0 free .. 252, 253 inscribed, 254 lethal, 255 no information.
  const std::vector<std::uint8_t> values = {0, 126, 252, 253, 254, 255};
  const double c_max = 80.0;  // the TERP layer writes the scaled cost 0..c_max as 0..252
  const PlannerMap map = fromCostmapValues(values.data(), 6, 1, -1.0, 2.0, 0.5, c_max);
  ASSERT_EQ(map.cost.size(), 6);
  int lethal = 0;
  for (int r = 0; r < map.lethal.rows(); ++r) {
    for (int c = 0; c < map.lethal.cols(); ++c) lethal += map.lethal(r, c) ? 1 : 0;
  }
  EXPECT_EQ(lethal, 3);
  // The cell of each value, found through the mapping (world-aligned, origin at the corner).
  const auto at = [&](int i) {
    const Cell cell = map.mapping.cellOf({-1.0 + 0.25 + 0.5 * i, 2.0 + 0.25});
    return std::pair<float, bool>{map.cost(cell.row, cell.col), map.lethal(cell.row, cell.col)};
  };
  EXPECT_EQ(at(0), std::make_pair(0.0f, false));
  EXPECT_FLOAT_EQ(at(1).first, 40.0f) << "half of 252 is half of C_max, on TERP's 0..100 scale";
  EXPECT_FALSE(at(1).second);
  EXPECT_FLOAT_EQ(at(2).first, 80.0f);
  EXPECT_FALSE(at(2).second);
  for (int i = 3; i < 6; ++i) EXPECT_TRUE(at(i).second) << "value " << int(values[i]);
  EXPECT_EQ(at(5), std::make_pair(100.0f, true)) << "NO_INFORMATION must never read as free";
  EXPECT_FALSE(map.hasElevation()) << "a master grid has no E: the tilt checks are off";
}

TEST(FromOccupancyGrid, UnknownAndHundredAreLethal) {
  nav_msgs::OccupancyGrid grid;
  grid.info.width = 4;
  grid.info.height = 1;
  grid.info.resolution = 1.0;
  grid.info.origin.orientation.w = 1.0;
  grid.data = {0, 50, 100, -1};
  const PlannerMap map = fromOccupancyGrid(grid, 80.0);
  const auto lethal_at = [&](double x) {
    const Cell cell = map.mapping.cellOf({x, 0.5});
    return map.lethal(cell.row, cell.col);
  };
  EXPECT_FALSE(lethal_at(0.5));
  EXPECT_FALSE(lethal_at(1.5));
  EXPECT_TRUE(lethal_at(2.5));
  EXPECT_TRUE(lethal_at(3.5)) << "unknown (-1) must never read as free";
  const Cell half = map.mapping.cellOf({1.5, 0.5});
  EXPECT_FLOAT_EQ(map.cost(half.row, half.col), 50.f * 80.f / 99.f)
      << "terp_costmap_node's 0..99 stand for 0..c_max";
  grid.data.pop_back();
  EXPECT_THROW(fromOccupancyGrid(grid, 80.0), std::invalid_argument);
}

TEST(AddLethalCells, OtherLayersObstaclesJoinTheFrameUnknownAndInscribedDoNot) {
  // A 4 x 4 heading-aligned frame of 1 m cells around the origin, yaw 90 deg (ahead = +y), over
  // a master grid of 0.5 m cells from (-4, -4): 16 x 16.
  const int n = 16;
  std::vector<std::uint8_t> master(n * n, 0);
  const auto set = [&](double x, double y, std::uint8_t v) {
    master[static_cast<int>((y + 4.0) / 0.5) * n + static_cast<int>((x + 4.0) / 0.5)] = v;
  };
  // The frame's cell centres lie at x in {-2, -1, 0, 1}, y in {-1, 0, 1, 2}.
  set(1.0, 1.0, 254);    // lethal under the centre of a frame cell
  set(-1.0, -1.0, 255);  // unknown: the frame's own
  set(0.0, 2.0, 253);    // inscribed: the planner inflates by its own footprint
  set(0.7, 0.7, 254);    // lethal, but under no frame cell's centre
  PlannerMap map = makePlannerMap(Grid::Zero(4, 4), MaskGrid::Zero(4, 4),
                                  CellMapping::headingAligned(4, 1.0, 0.0, 0.0, M_PI / 2));
  EXPECT_EQ(addLethalCells(map, master.data(), n, n, -4.0, -4.0, 0.5), 1u);
  const Cell hit = map.mapping.cellOf({1.0, 1.0});
  EXPECT_TRUE(map.lethal(hit.row, hit.col));
  EXPECT_EQ(map.lethal.count(), 1);
  EXPECT_EQ(addLethalCells(map, master.data(), n, n, -4.0, -4.0, 0.5), 0u) << "already lethal";
}

TEST(SafeTwist, NeverNaNNeverOutsideTheLimits) {
  PlannerParams limits;
  const geometry_msgs::Twist nan = safeTwist(std::nan(""), 0.1, limits);
  EXPECT_EQ(nan.linear.x, 0.0);
  EXPECT_EQ(nan.angular.z, 0.0);
  const geometry_msgs::Twist fast = safeTwist(10.0, -10.0, limits);
  EXPECT_EQ(fast.linear.x, limits.velocity.max_v);
  EXPECT_EQ(fast.angular.z, -limits.velocity.max_omega);
  const geometry_msgs::Twist back = safeTwist(-10.0, 0.0, limits);
  EXPECT_EQ(back.linear.x, -limits.planner.backoff_speed) << "the back-off, no faster";
}

TEST(LaserScanPoints, ValidBeamsOnlyPlacedByTheTransform) {
  sensor_msgs::LaserScan scan;
  scan.angle_min = 0.0f;
  scan.angle_increment = static_cast<float>(M_PI / 2);  // beams at 0, 90, 180, 270 deg, ...
  scan.range_min = 0.2f;
  scan.range_max = 10.0f;
  const float inf = std::numeric_limits<float>::infinity();
  // ok, ok, below range_min, no return (inf), NaN, beyond max_range (5 m), beyond range_max
  scan.ranges = {1.0f, 2.0f, 0.1f, inf, std::nanf(""), 6.0f, 11.0f};
  Eigen::Isometry3d to_planning = Eigen::Isometry3d::Identity();
  to_planning.translate(Eigen::Vector3d(10.0, -3.0, 0.5));
  to_planning.rotate(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const auto points = laserScanPoints(scan, to_planning, 5.0);
  ASSERT_EQ(points.size(), 2u);
  // Beam 0 (1 m ahead of the laser) and beam 1 (2 m to its left), the laser turned by 90 deg.
  EXPECT_NEAR(points[0].x(), 10.0, 1e-6);
  EXPECT_NEAR(points[0].y(), -2.0, 1e-6);
  EXPECT_NEAR(points[1].x(), 8.0, 1e-6);
  EXPECT_NEAR(points[1].y(), -3.0, 1e-6);

  // A tilted laser: its hits' planar positions are where the tilted beam ends.
  Eigen::Isometry3d pitched = Eigen::Isometry3d::Identity();
  pitched.rotate(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()));
  scan.ranges = {2.0f};
  const auto tilted = laserScanPoints(scan, pitched, 5.0);
  ASSERT_EQ(tilted.size(), 1u);
  EXPECT_NEAR(tilted[0].x(), 2.0 * std::cos(0.5), 1e-6);

  scan.angle_increment = std::nanf("");
  EXPECT_TRUE(laserScanPoints(scan, to_planning, 5.0).empty()) << "broken angles: no points";
}

}  // namespace
}  // namespace terp_local_planner

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
