#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "terp_local_planner/obstacle_frame_buffer.h"

namespace terp_local_planner {
namespace {

std::vector<Eigen::Vector2d> at(double x) {
  return {Eigen::Vector2d(x, 0.0)};
}

TEST(ObstacleFrameBuffer, KeepsOneFramePerPeriodNewestFirstUpToK) {
  ObstacleFrameBuffer buffer(3, 0.1, 0.5);
  // A 40 Hz scanner: every fourth scan becomes a frame (0.0, 0.1, 0.2, 0.3 s).
  for (int i = 0; i <= 12; ++i) ASSERT_TRUE(buffer.add(0.025 * i, at(i)));
  const auto frames = buffer.frames(0.3);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0][0].x(), 12.0);  // 0.3 s, newest first
  EXPECT_EQ(frames[1][0].x(), 8.0);   // 0.2 s
  EXPECT_EQ(frames[2][0].x(), 4.0);   // 0.1 s; 0.0 s dropped beyond k = 3
  EXPECT_EQ(buffer.skipped(), 9u);
  EXPECT_DOUBLE_EQ(buffer.newestStamp(), 0.3);
}

TEST(ObstacleFrameBuffer, StaleScansStopFeedingInsteadOfFreezingObstacles) {
  ObstacleFrameBuffer buffer(10, 0.1, 0.5);
  EXPECT_TRUE(buffer.stale(0.0)) << "nothing yet";
  EXPECT_TRUE(buffer.frames(0.0).empty());
  for (int i = 0; i < 5; ++i) buffer.add(0.1 * i, at(i));
  EXPECT_EQ(buffer.frames(0.5).size(), 5u);
  EXPECT_FALSE(buffer.stale(0.9));
  EXPECT_TRUE(buffer.stale(0.91)) << "newest 0.4 s + max_age 0.5 s";
  EXPECT_TRUE(buffer.frames(0.91).empty());
  // Scans resume after the gap: the frames before it are not mixed with the new ones.
  buffer.add(2.0, at(20));
  const auto after = buffer.frames(2.0);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0][0].x(), 20.0);
}

TEST(ObstacleFrameBuffer, RefusesOutOfOrderAndNonFiniteStampsDropsNonFinitePoints) {
  ObstacleFrameBuffer buffer(4, 0.1, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(buffer.add(1.0, {Eigen::Vector2d(1, 1), Eigen::Vector2d(nan, 0)}));
  EXPECT_FALSE(buffer.add(0.5, at(5))) << "older than the newest frame";
  EXPECT_FALSE(buffer.add(nan, at(6)));
  EXPECT_EQ(buffer.refused(), 2u);
  const auto frames = buffer.frames(1.0);
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_EQ(frames[0].size(), 1u) << "the NaN point is dropped";
  EXPECT_TRUE(buffer.add(1.0 + 0.1, {}));  // exactly one period later: a frame, even empty
  EXPECT_EQ(buffer.frames(1.1).size(), 2u);
  EXPECT_TRUE(buffer.frames(1.1)[0].empty());
  buffer.clear();
  EXPECT_TRUE(buffer.stale(1.1));
  EXPECT_THROW(ObstacleFrameBuffer(0, 0.1, 1.0), std::invalid_argument);
  EXPECT_THROW(ObstacleFrameBuffer(3, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(ObstacleFrameBuffer(3, 0.1, nan), std::invalid_argument);
}

}  // namespace
}  // namespace terp_local_planner
