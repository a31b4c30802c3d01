// The planner's ROS conversions (planner_conversions.h) without a ROS master: what each cell value
// of costmap_2d and of an OccupancyGrid becomes for the planner core. Unknown space is never free.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include "terp_local_planner/planner_conversions.h"

namespace terp_local_planner {
namespace {

TEST(FromCostmapValues, UnknownInscribedAndLethalAreLethalTheRestScalesOntoTheCost) {
  // costmap_2d's contract: 0 free .. 252, 253 inscribed, 254 lethal, 255 no information.
  const std::vector<std::uint8_t> values = {0, 126, 252, 253, 254, 255};
  const PlannerMap map = fromCostmapValues(values.data(), 6, 1, -1.0, 2.0, 0.5);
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
  EXPECT_FLOAT_EQ(at(1).first, 126 * 99.0f / 252.0f);
  EXPECT_FALSE(at(1).second);
  EXPECT_FLOAT_EQ(at(2).first, 99.0f);
  EXPECT_FALSE(at(2).second);
  for (int i = 3; i < 6; ++i) EXPECT_TRUE(at(i).second) << "value " << int(values[i]);
  EXPECT_EQ(at(5), std::make_pair(99.0f, true)) << "NO_INFORMATION must never read as free";
}

TEST(FromOccupancyGrid, UnknownAndHundredAreLethal) {
  nav_msgs::OccupancyGrid grid;
  grid.info.width = 4;
  grid.info.height = 1;
  grid.info.resolution = 1.0;
  grid.info.origin.orientation.w = 1.0;
  grid.data = {0, 50, 100, -1};
  const PlannerMap map = fromOccupancyGrid(grid);
  const auto lethal_at = [&](double x) {
    const Cell cell = map.mapping.cellOf({x, 0.5});
    return map.lethal(cell.row, cell.col);
  };
  EXPECT_FALSE(lethal_at(0.5));
  EXPECT_FALSE(lethal_at(1.5));
  EXPECT_TRUE(lethal_at(2.5));
  EXPECT_TRUE(lethal_at(3.5)) << "unknown (-1) must never read as free";
  grid.data.pop_back();
  EXPECT_THROW(fromOccupancyGrid(grid), std::invalid_argument);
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

}  // namespace
}  // namespace terp_local_planner

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
