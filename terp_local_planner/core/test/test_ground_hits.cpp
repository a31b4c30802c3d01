// dropGroundHits(): a level ring's hits on rising ground go, obstacles standing on it stay.
#include <gtest/gtest.h>

#include <cmath>

#include "terp_local_planner/ground_hits.h"
#include "terp_local_planner/local_planner.h"

namespace terp_local_planner {
namespace {

constexpr int kN = 40;
constexpr double kRes = 0.5;

struct Ground {
  Grid elevation = Grid::Zero(kN, kN);
  Grid cost = Grid::Zero(kN, kN);
  MaskGrid lethal = MaskGrid::Zero(kN, kN);
  CellMapping mapping = CellMapping::headingAligned(kN, kRes);  // the robot at the origin, +x
  CostMapView view() const { return {&cost, &lethal, mapping, &elevation}; }
  /// E = h(x) for the cells' centres (x ahead of the robot).
  template <class H>
  void rise(H&& h) {
    for (int r = 0; r < kN; ++r) {
      for (int c = 0; c < kN; ++c) {
        elevation(r, c) = static_cast<float>(h(mapping.centreOf({r, c}).x()));
      }
    }
  }
};

VelocityParams ring() {
  VelocityParams p;
  p.ground_hit_height = 0.5;  // the DWA-RL env's ring above base_footprint
  return p;
}

TEST(GroundHits, ASlopeTheRingRunsIntoIsGround) {
  Ground g;
  const double slope = std::tan(20.0 * M_PI / 180.0);
  g.rise([&](double x) { return slope * std::max(0.0, x - 0.5); });
  // The level beam meets the slope where it has risen 0.5 m: 0.5 + 0.5 / tan 20 = 1.87 m ahead.
  EXPECT_TRUE(groundExplainsHit({1.9, 0.0}, {0.0, 0.0}, g.view(), ring()));
  EXPECT_TRUE(groundExplainsHit({1.9, 0.4}, {0.0, 0.0}, g.view(), ring()));
  // Where the ground is still 0.3 m below the beam, a hit is something standing on it.
  EXPECT_FALSE(groundExplainsHit({1.0, 0.0}, {0.0, 0.0}, g.view(), ring()));
  VelocityParams off = ring();
  off.ground_hit_height = 0.0;
  EXPECT_FALSE(groundExplainsHit({1.9, 0.0}, {0.0, 0.0}, g.view(), off)) << "0 keeps every hit";
  CostMapView blind = g.view();
  blind.elevation = nullptr;
  EXPECT_FALSE(groundExplainsHit({1.9, 0.0}, {0.0, 0.0}, blind, ring())) << "no E, no judgement";
}

TEST(GroundHits, AnObstacleOnTheGroundStaysWhetherTheMapShowsItOrNot) {
  Ground g;  // flat: a cylinder the true-terrain map does not show
  EXPECT_FALSE(groundExplainsHit({3.0, 0.0}, {0.0, 0.0}, g.view(), ring()));
  // A LiDAR map shows it: 1.2 m of E in its cells, a step from the ground in front.
  g.rise([](double x) { return x > 2.8 && x < 3.6 ? 1.2 : 0.0; });
  EXPECT_FALSE(groundExplainsHit({3.0, 0.0}, {0.0, 0.0}, g.view(), ring()));
  // The same obstacle on a slope that reached the ring's height before it: the step still shows.
  g.rise([](double x) { return x < 2.8 ? 0.2 * x : 1.8; });
  EXPECT_FALSE(groundExplainsHit({3.0, 0.0}, {0.0, 0.0}, g.view(), ring()));
  EXPECT_FALSE(groundExplainsHit({30.0, 0.0}, {0.0, 0.0}, g.view(), ring())) << "off the map";
}

TEST(GroundHits, FramesLoseTheirGroundHitsAndThePlannerCountsThem) {
  Ground g;
  const double slope = std::tan(25.0 * M_PI / 180.0);
  g.rise([&](double x) { return slope * std::max(0.0, x - 0.5); });
  const std::vector<std::vector<Eigen::Vector2d>> frames = {{{1.6, 0.0}, {1.6, 0.5}, {-3.0, 0.0}},
                                                            {{1.6, -0.5}}};
  std::size_t dropped = 0;
  const auto kept = dropGroundHits(frames, {0.0, 0.0}, g.view(), ring(), &dropped);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].size(), 1u);
  EXPECT_EQ(kept[0][0], Eigen::Vector2d(-3.0, 0.0)) << "a point behind, on flat ground, stays";
  EXPECT_TRUE(kept[1].empty());
  EXPECT_EQ(dropped, 3u);

  PlannerParams p;
  p.velocity = ring();
  LocalPlanner planner(p);
  planner.setGoal({8.0, 0.0});
  const PlannerOutput out = planner.computeVelocity(g.view(), 1, RobotState{}, frames);
  EXPECT_EQ(out.ground_hits, 3u);
  PlannerParams keep_all;
  keep_all.velocity.ground_hit_height = 0.0;
  LocalPlanner unfiltered(keep_all);
  unfiltered.setGoal({8.0, 0.0});
  EXPECT_EQ(unfiltered.computeVelocity(g.view(), 1, RobotState{}, frames).ground_hits, 0u);
}

}  // namespace
}  // namespace terp_local_planner
