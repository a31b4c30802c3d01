#include <gtest/gtest.h>

#include <cmath>

#include "terp_local_planner/route.h"
#include "terp_local_planner/waypoint_selector.h"

namespace terp_local_planner {
namespace {

// A world-aligned 100 x 100 map of 0.5 m cells over x, y in [0, 50), cost 5 everywhere.
struct Ground {
  Grid cost = Grid::Constant(100, 100, 5.f);
  MaskGrid lethal = MaskGrid::Constant(100, 100, false);
  MaskGrid observed = MaskGrid::Constant(100, 100, true);
  CellMapping mapping = CellMapping::worldAligned(0.0, 0.0, 0.5);
  CostMapView view() const {
    CostMapView v{&cost, &lethal, mapping};
    v.observed = &observed;
    return v;
  }
  void wall(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    for (int k = 0; k <= 400; ++k) {
      const Cell c = mapping.cellOf(a + (b - a) * (k / 400.0));
      lethal(c.row, c.col) = true;
    }
  }
  bool crossesLethal(const Route& r) const {
    const MaskGrid blocked = inflateLethal(lethal, 0.5, 0.5);
    for (const Cell& c : r.cells) {
      if (blocked(c.row, c.col)) return true;
    }
    return false;
  }
};

double length(const Route& r) {
  double l = 0;
  for (std::size_t i = 1; i < r.points.size(); ++i) l += (r.points[i] - r.points[i - 1]).norm();
  return l;
}

TEST(Route, GoesRoundADeadEndItHasSeen) {
  // A U of walls open towards the robot, the goal behind its bottom: the route leaves the U
  // aside and reaches the goal, clear of the walls and their inflation.
  Ground g;
  g.wall({20, 15}, {20, 35});  // the bottom of the U, across the line
  g.wall({12, 15}, {20, 15});
  g.wall({12, 35}, {20, 35});
  const Eigen::Vector2d robot(5, 25), goal(30, 25);
  const Route r = planRoute(g.view(), robot, goal, PlannerParams{});
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.reaches_goal);
  EXPECT_EQ(r.points.back(), goal);
  EXPECT_EQ(g.mapping.cellOf(r.points.front()), g.mapping.cellOf(robot));
  EXPECT_FALSE(g.crossesLethal(r));
  EXPECT_GT(length(r), 30.0);  // round an arm of the U: the straight line is 25 m
  EXPECT_GT(r.cells_settled, 0u);
  EXPECT_FALSE(routeBlocked(r, g.view(), robot, PlannerParams{}));
}

TEST(Route, UnknownGroundCostsWhatUnknownCostSays) {
  // Two ways round a wall across the middle: the north end of the wall is known ground, the
  // south end is never observed but shorter. Unknown at cost 0 takes the short way; at 100 the
  // known one.
  Ground g;
  g.wall({25, 10}, {25, 45});  // open to the south (y < 10) and the north (y > 45)
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) g.observed(r, c) = g.mapping.centreOf({r, c}).y() > 11.0;
  }
  PlannerParams p;
  const Eigen::Vector2d robot(10, 20), goal(40, 20);
  p.route.unknown_cost = 0.0;
  const Route cheap = planRoute(g.view(), robot, goal, p);
  p.route.unknown_cost = 100.0;
  const Route dear = planRoute(g.view(), robot, goal, p);
  ASSERT_TRUE(cheap.reaches_goal && dear.reaches_goal);
  double south = 1e9, north = -1e9;
  for (const auto& q : cheap.points) south = std::min(south, q.y());
  for (const auto& q : dear.points) north = std::max(north, q.y());
  EXPECT_LT(south, 10.0) << "round the unknown south end";
  EXPECT_GT(north, 45.0) << "round the known north end";
  EXPECT_LT(length(cheap), length(dear));
}

TEST(Route, RouteDistanceWeightTradesLengthForCost) {
  // A band of dear ground (C 60 against 5) 4 m wide across the 30 m straight line, ending 15 m
  // north of it. Crossing it costs 4 x 55 = 220 more; the way round its end adds ~12 m. At
  // route_distance_weight 1 those cost (5 + 1) x 12 = 72 < 220 and the route goes round; at 20
  // they cost (5 + 20) x 12 = 300 > 220 and the route crosses the band.
  Ground g;
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) {
      const Eigen::Vector2d q = g.mapping.centreOf({r, c});
      if (q.x() > 23 && q.x() < 27 && q.y() < 40) g.cost(r, c) = 60.f;
    }
  }
  PlannerParams p;
  const Eigen::Vector2d robot(10, 25), goal(40, 25);
  p.route.route_distance_weight = 1.0;
  const Route round = planRoute(g.view(), robot, goal, p);
  p.route.route_distance_weight = 20.0;
  const Route across = planRoute(g.view(), robot, goal, p);
  ASSERT_TRUE(round.reaches_goal && across.reaches_goal);
  double north = -1e9, across_north = -1e9;
  for (const auto& q : round.points) north = std::max(north, q.y());
  for (const auto& q : across.points) across_north = std::max(across_north, q.y());
  EXPECT_GT(north, 40.0) << "round the band's north end";
  EXPECT_LT(across_north, 30.0) << "straight across the band";
  EXPECT_LT(length(across), length(round) - 10.0);
  // The waypoint search's distance_weight is not the route's.
  p.waypoint.distance_weight = 20.0;
  p.route.route_distance_weight = 1.0;
  EXPECT_EQ(planRoute(g.view(), robot, goal, p).cells, round.cells);
}

TEST(Route, AGoalItCannotReachGivesTheWayToTheNearestReachableCell) {
  Ground g;
  const Eigen::Vector2d robot(5, 25);
  // The goal walled in (a ring round it): the route stops at the ring's inflated edge.
  for (int k = 0; k < 720; ++k) {
    const double a = k * M_PI / 360;
    const Cell c =
        g.mapping.cellOf(Eigen::Vector2d(35, 25) + 3.0 * Eigen::Vector2d(std::cos(a), std::sin(a)));
    g.lethal(c.row, c.col) = true;
  }
  const Route walled = planRoute(g.view(), robot, {35, 25}, PlannerParams{});
  ASSERT_TRUE(walled.ok);
  EXPECT_FALSE(walled.reaches_goal);
  EXPECT_EQ(walled.message, "the goal cannot be reached over the ground seen");
  EXPECT_NEAR((walled.points.back() - Eigen::Vector2d(35, 25)).norm(), 4.0, 0.8);
  // A goal off the map: towards it, to the map's edge.
  const Route off = planRoute(g.view(), robot, {80, 25}, PlannerParams{});
  ASSERT_TRUE(off.ok);
  EXPECT_FALSE(off.reaches_goal);
  EXPECT_EQ(off.message, "the goal lies outside the route's map");
  EXPECT_NEAR(off.points.back().x(), 49.75, 1e-9);
  // Bad input: said, not thrown.
  EXPECT_FALSE(planRoute(g.view(), {-5, 0}, {35, 25}, PlannerParams{}).ok);
  EXPECT_FALSE(planRoute(g.view(), robot, {NAN, 0}, PlannerParams{}).ok);
  Ground bad;
  bad.cost(3, 3) = -1.f;
  EXPECT_EQ(planRoute(bad.view(), robot, {35, 25}, PlannerParams{}).message,
            "the route's map has a bad cost");
}

TEST(Route, IsBlockedWhenTheGroundAheadOnItTurnsLethalNotBehind) {
  Ground g;
  const Eigen::Vector2d robot(5, 25), goal(45, 25);
  const Route r = planRoute(g.view(), robot, goal, PlannerParams{});
  ASSERT_TRUE(r.reaches_goal);
  Ground ahead = g;
  ahead.wall({30, 20}, {30, 30});
  EXPECT_TRUE(routeBlocked(r, ahead.view(), {10, 25}, PlannerParams{}));
  Ground behind = g;
  behind.wall({7, 20}, {7, 30});  // the robot has driven on to x = 12
  EXPECT_FALSE(routeBlocked(r, behind.view(), {12, 25}, PlannerParams{}));
  EXPECT_TRUE(routeBlocked(r, behind.view(), {4, 25}, PlannerParams{}));
}

TEST(Route, KeepsTheRouteFollowedUnlessTheNewOneIsCheaperByTheHysteresis) {
  // A wall across the line with two equal ways round it, north and south. The route followed
  // goes south; planned again, the search may take either.
  Ground g;
  g.wall({25, 15}, {25, 35});
  const Eigen::Vector2d robot(10, 25), goal(40, 25);
  auto south = [](const Route& r) {
    double y = 1e9;
    for (const auto& q : r.points) y = std::min(y, q.y());
    return y < 15.0;
  };
  PlannerParams p;
  Ground southern = g;  // the north dearer, to get the southern way
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) {
      if (g.mapping.centreOf({r, c}).y() > 25.0) southern.cost(r, c) = 50.f;
    }
  }
  const Route followed = planRoute(southern.view(), robot, goal, p);
  ASSERT_TRUE(followed.reaches_goal && south(followed));
  // Driven on a little, now north of the line: the search alone would take the northern way.
  const Eigen::Vector2d on(12.2, 26.1);

  p.route.route_hysteresis = 0.2;
  const Route kept = planRoute(g.view(), on, goal, p, followed.points);
  ASSERT_TRUE(kept.reaches_goal);
  EXPECT_TRUE(kept.kept);
  EXPECT_TRUE(south(kept));
  EXPECT_EQ(kept.points.back(), goal);
  EXPECT_EQ(g.mapping.cellOf(kept.points.front()), g.mapping.cellOf(on));
  for (std::size_t i = 1; i < kept.cells.size(); ++i) {  // one connected path of cells
    EXPECT_LE(std::abs(kept.cells[i].row - kept.cells[i - 1].row), 1);
    EXPECT_LE(std::abs(kept.cells[i].col - kept.cells[i - 1].col), 1);
  }
  const Route fresh = planRoute(g.view(), on, goal, p);
  EXPECT_FALSE(fresh.kept);
  EXPECT_FALSE(south(fresh));
  EXPECT_GE(kept.cost, fresh.cost);
  EXPECT_GE(fresh.cost, 0.8 * kept.cost) << "within the hysteresis, or it would not be kept";

  p.route.route_hysteresis = 0.0;  // off: the search's own route, whichever way it goes
  const Route off = planRoute(g.view(), on, goal, p, followed.points);
  EXPECT_FALSE(off.kept);
  EXPECT_EQ(off.cells, fresh.cells);

  p.route.route_hysteresis = 0.2;
  Ground northern = g;  // now the south is dearer by far more than 20 %: the new way wins
  for (int r = 0; r < 100; ++r) {
    for (int c = 0; c < 100; ++c) {
      if (g.mapping.centreOf({r, c}).y() < 25.0) northern.cost(r, c) = 50.f;
    }
  }
  const Route switched = planRoute(northern.view(), on, goal, p, followed.points);
  EXPECT_FALSE(switched.kept);
  EXPECT_FALSE(south(switched));

  Ground walled = g;  // the southern way walled off: never kept, however small the gain
  walled.wall({25, 0}, {25, 15});
  p.route.route_hysteresis = 0.9;
  const Route round = planRoute(walled.view(), on, goal, p, followed.points);
  EXPECT_FALSE(round.kept);
  EXPECT_FALSE(walled.crossesLethal(round));

  const Route elsewhere = planRoute(g.view(), on, {40, 30}, p, followed.points);
  EXPECT_FALSE(elsewhere.kept) << "a route to another goal is not the one followed";
}

TEST(RouteTracker, PlansEveryPeriodAtOnceForANewGoalAndWhenBlockedAhead) {
  Ground g;
  PlannerParams p;  // route_period 1 s
  RouteTracker tracker(p);
  const Eigen::Vector2d robot(5, 25), goal(40, 25);
  const auto first = tracker.update(g.view(), robot, goal, 10.0);
  ASSERT_FALSE(first.empty());
  EXPECT_TRUE(tracker.planned());
  EXPECT_EQ(first.back(), goal);
  EXPECT_EQ(tracker.routes(), 1u);
  // Within the period on unchanged ground: the route kept, not planned again.
  EXPECT_EQ(tracker.update(g.view(), robot, goal, 10.5), first);
  EXPECT_FALSE(tracker.planned());
  // The period over: planned again.
  tracker.update(g.view(), robot, goal, 11.0);
  EXPECT_TRUE(tracker.planned());
  EXPECT_EQ(tracker.routes(), 2u);
  // A new goal: at once.
  const auto other = tracker.update(g.view(), robot, {40, 35}, 11.1);
  EXPECT_TRUE(tracker.planned());
  EXPECT_EQ(other.back(), Eigen::Vector2d(40, 35));
  // A wall across the route ahead: at once, and round it.
  tracker.update(g.view(), robot, goal, 11.2);
  Ground walled = g;
  walled.wall({20, 15}, {20, 35});
  EXPECT_FALSE(tracker.update(walled.view(), robot, goal, 11.3).empty());
  EXPECT_TRUE(tracker.planned());
  EXPECT_EQ(tracker.routes(), 5u);
  EXPECT_FALSE(walled.crossesLethal(tracker.last()));
  // reset(): a new drive plans at once, whatever the time.
  tracker.reset();
  EXPECT_EQ(tracker.routes(), 0u);
  tracker.update(walled.view(), robot, goal, 11.35);
  EXPECT_TRUE(tracker.planned());
  EXPECT_THROW(RouteTracker([] {
                 PlannerParams bad;
                 bad.route.route_period = 0.0;
                 return bad;
               }()),
               ParameterError);
}

TEST(RouteTracker, FollowsTowardsAGoalItCannotReachThenTheGoal) {
  Ground g;
  for (int k = 0; k < 720; ++k) {  // the goal walled in
    const double a = k * M_PI / 360;
    const Cell c =
        g.mapping.cellOf(Eigen::Vector2d(35, 25) + 3.0 * Eigen::Vector2d(std::cos(a), std::sin(a)));
    g.lethal(c.row, c.col) = true;
  }
  RouteTracker tracker{PlannerParams{}};
  const auto follow = tracker.update(g.view(), {5, 25}, {35, 25}, 0.0);
  ASSERT_FALSE(tracker.last().reaches_goal);
  ASSERT_EQ(follow.size(), tracker.last().points.size() + 1);
  EXPECT_EQ(follow.back(), Eigen::Vector2d(35, 25));
  EXPECT_EQ(routeToFollow(tracker.last(), {35, 25}), follow);
  EXPECT_TRUE(routeToFollow(Route{}, {35, 25}).empty());
  const Eigen::AlignedBox2d box = routeBox({5, 25}, {35, 20}, RouteParams{});  // margin 10 m
  EXPECT_EQ(box.min(), Eigen::Vector2d(-5, 10));
  EXPECT_EQ(box.max(), Eigen::Vector2d(45, 35));
}

}  // namespace
}  // namespace terp_local_planner
