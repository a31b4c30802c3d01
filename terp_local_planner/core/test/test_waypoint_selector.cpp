#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "terp_local_planner/waypoint_selector.h"

namespace terp_local_planner {
namespace {

constexpr int kN = 41;
constexpr double kRes = 0.5;
const Cell kRobot{20, 20};

// Straight ahead is decreasing row (the TERP grid convention); far away, so outside the map.
Eigen::Vector2d goalAt(double angle_deg, double distance_cells = 1000) {
  const double a = angle_deg * M_PI / 180.0;  // positive: towards increasing column
  return {kRobot.row - distance_cells * std::cos(a), kRobot.col + distance_cells * std::sin(a)};
}

double angleFromAhead(const Cell& c) {
  return std::atan2(c.col - kRobot.col, kRobot.row - c.row) * 180.0 / M_PI;
}

// The paper's rule (Eq. 13-14: least path cost, the goal distance only for ties) at a fixed radius.
WaypointParams fixedRadius(double radius) {
  WaypointParams p;
  p.min_radius = p.max_radius = radius;
  p.progress_weight = 0.0;
  return p;
}

void expectConnected(const std::vector<Cell>& path, const MaskGrid& lethal) {
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), kRobot);
  for (std::size_t i = 1; i < path.size(); ++i) {
    EXPECT_LE(std::abs(path[i].row - path[i - 1].row), 1);
    EXPECT_LE(std::abs(path[i].col - path[i - 1].col), 1);
    EXPECT_FALSE(lethal(path[i].row, path[i].col)) << "path enters a lethal cell";
  }
}

// A rows x rows grid of costs drawn uniformly from [0, 100) by `rng`.
Grid randomCost(int rows, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.f, 100.f);
  Grid cost(rows, rows);
  for (int i = 0; i < cost.size(); ++i) cost.data()[i] = u(rng);
  return cost;
}

TEST(GridDijkstra, SmallCaseByHand) {
  // . 2 .      costs, with the centre cell lethal (L) and the source S at (1, 0);
  // S L .      resolution 1 m, distance_weight 1: an edge costs step * (mean C + 1).
  // . . .
  Grid cost = Grid::Zero(3, 3);
  cost(0, 1) = 2.0f;
  MaskGrid lethal = MaskGrid::Constant(3, 3, false);
  lethal(1, 1) = true;
  const DijkstraResult d = gridDijkstra(cost, lethal, {1, 0}, 1.0, 1.0);
  EXPECT_DOUBLE_EQ(d.cost(1, 0), 0.0);
  EXPECT_DOUBLE_EQ(d.cost(0, 0), 1.0);        // one straight step
  EXPECT_DOUBLE_EQ(d.cost(0, 1), 1.0 + 2.0);  // via (0, 0): the diagonal would cut L's corner
  EXPECT_DOUBLE_EQ(d.cost(2, 1), 2.0);        // via (2, 0), for the same reason
  EXPECT_DOUBLE_EQ(d.cost(2, 2), 3.0);
  EXPECT_DOUBLE_EQ(d.cost(0, 2), 5.0);    // 1 + 2 + 2 over the top, or 5 x 1 below
  EXPECT_TRUE(std::isinf(d.cost(1, 1)));  // lethal: never entered
  const std::vector<Cell> path = d.pathTo({2, 2});
  ASSERT_EQ(path.size(), 4u);
  EXPECT_EQ(path[1], (Cell{2, 0}));
  EXPECT_TRUE(d.pathTo({1, 1}).empty());
  EXPECT_EQ(d.settled, 8u);  // exhaustive: every cell but the lethal one, once each
}

TEST(GridDijkstra, SettledCountsTheSearchsWorkAndTheEarlyStopCutsIt) {
  const Grid cost = Grid::Zero(40, 40);
  const MaskGrid lethal = MaskGrid::Constant(40, 40, false);
  EXPECT_EQ(gridDijkstra(cost, lethal, {20, 20}, 0.5, 1.0).settled, 1600u);
  // A target two cells away: the search stops after settling the cells no farther than it.
  const DijkstraResult near = gridDijkstra(cost, lethal, {20, 20}, 0.5, 1.0, {{20, 22}});
  EXPECT_GE(near.settled, 9u);
  EXPECT_LT(near.settled, 40u);
  // The waypoint selection reports its search's count.
  const WaypointResult w =
      selectWaypoint(cost, lethal, 0.5, {20, 20}, {0.0, 20.0}, WaypointParams{});
  ASSERT_TRUE(w.ok()) << w.message;
  EXPECT_GT(w.cells_settled, 0u);
  EXPECT_LE(w.cells_settled, 1600u);
}

TEST(GridDijkstra, APathCostsWhatTheSearchSaysAndForbiddenMovesCostInfinity) {
  std::mt19937 rng(5);
  const Grid cost = randomCost(25, rng);
  const MaskGrid lethal = cost.array() > 85.f;
  const EdgeCost uphill = [](const Cell& from, int dr, int dc) { return 0.3 * (dr + 1) + dc * dc; };
  const DijkstraResult d = gridDijkstra(cost, lethal, {12, 12}, 0.5, 1.0, {}, 0.0, uphill);
  int checked = 0;
  for (int r = 0; r < 25; r += 3) {
    for (int c = 0; c < 25; c += 3) {
      if (!std::isfinite(d.cost(r, c))) continue;
      const std::vector<Cell> path = d.pathTo({r, c});
      // The same additions in the same order: equal to the last bit.
      EXPECT_EQ(gridPathCost(cost, lethal, path, 0.5, 1.0, uphill), d.cost(r, c));
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
  const double inf = std::numeric_limits<double>::infinity();
  Grid flat = Grid::Constant(5, 5, 2.f);
  MaskGrid none = MaskGrid::Constant(5, 5, false);
  EXPECT_DOUBLE_EQ(gridPathCost(flat, none, {{0, 0}, {0, 1}, {0, 1}, {1, 2}}, 0.5, 1.0),
                   0.5 * 3.0 + 0.5 * std::sqrt(2.0) * 3.0);
  EXPECT_EQ(gridPathCost(flat, none, {{0, 0}, {0, 2}}, 0.5, 1.0), inf) << "not neighbours";
  EXPECT_EQ(gridPathCost(flat, none, {{0, 0}, {0, -1}}, 0.5, 1.0), inf) << "off the grid";
  MaskGrid corner = none;
  corner(0, 1) = true;
  EXPECT_EQ(gridPathCost(flat, corner, {{0, 0}, {1, 1}}, 0.5, 1.0), inf) << "a cut corner";
  EXPECT_EQ(gridPathCost(flat, corner, {{1, 1}, {0, 1}}, 0.5, 1.0), inf) << "into lethal";
  EXPECT_DOUBLE_EQ(gridPathCost(flat, corner, {{0, 1}, {1, 1}}, 0.5, 1.0), 1.5)
      << "out of a lethal first cell, as the search leaves its source";
}

TEST(GridDijkstra, EarlyStopIsExactForTheCheapestTargetAndBoundsTheOthers) {
  std::mt19937 rng(3);
  const Grid cost = randomCost(30, rng);
  const MaskGrid lethal = cost.array() > 90.f;
  const Cell source{15, 15};
  const DijkstraResult full = gridDijkstra(cost, lethal, source, 0.5, 1.0);
  const std::vector<Cell> targets{{3, 4}, {25, 27}, {15, 29}};
  const DijkstraResult early = gridDijkstra(cost, lethal, source, 0.5, 1.0, targets, 1e-9);
  double cheapest = std::numeric_limits<double>::infinity();
  for (const Cell& t : targets) cheapest = std::min(cheapest, full.cost(t.row, t.col));
  ASSERT_TRUE(std::isfinite(cheapest));
  int exact = 0;
  for (const Cell& t : targets) {
    EXPECT_GE(early.cost(t.row, t.col), full.cost(t.row, t.col));  // an upper bound at worst
    if (full.cost(t.row, t.col) == cheapest) {
      EXPECT_DOUBLE_EQ(early.cost(t.row, t.col), cheapest);
      ++exact;
    }
  }
  EXPECT_EQ(exact, 1);
  EXPECT_LT((early.cost.array() < std::numeric_limits<double>::infinity()).count(),
            (full.cost.array() < std::numeric_limits<double>::infinity()).count())
      << "the early stop settles fewer cells";
  // An unreachable target makes the search exhaustive: every cost is exact.
  MaskGrid walled = lethal;
  walled.row(0).setConstant(true);
  walled.row(1).setConstant(true);
  const DijkstraResult exhaustive = gridDijkstra(cost, walled, source, 0.5, 1.0, {{0, 5}}, 1e-9);
  const DijkstraResult reference = gridDijkstra(cost, walled, source, 0.5, 1.0);
  EXPECT_TRUE((exhaustive.cost.array() == reference.cost.array()).all());
}

TEST(GridDijkstra, WithTargetOffsetsTheBestScoringTargetAndItsTiesAreExact) {
  // A target scores its cost plus its offset: the early stop must settle every target that
  // scores within tie_tolerance of the best, whatever the offsets, and settle fewer cells than
  // the full search when the offsets are small beside the costs.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> small(0.0, 5.0), large(0.0, 500.0);
  int fewer = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Grid cost = randomCost(30, rng);
    const MaskGrid lethal = cost.array() > 92.f;
    const Cell source{15, 15};
    const DijkstraResult full = gridDijkstra(cost, lethal, source, 0.5, 1.0);
    std::vector<Cell> targets;
    std::vector<double> offsets;
    for (int k = 0; k < 12; ++k) {  // a ring of targets 8 cells out
      const double a = 2 * M_PI * k / 12;
      targets.push_back({15 + static_cast<int>(std::lround(8 * std::cos(a))),
                         15 + static_cast<int>(std::lround(8 * std::sin(a)))});
      offsets.push_back(trial % 2 ? large(rng) : small(rng));
    }
    const double tie = trial % 4 < 2 ? 1e-9 : 20.0;
    const DijkstraResult early =
        gridDijkstra(cost, lethal, source, 0.5, 1.0, targets, tie, nullptr, offsets);
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < targets.size(); ++k) {
      best = std::min(best, full.cost(targets[k].row, targets[k].col) + offsets[k]);
    }
    for (std::size_t k = 0; k < targets.size(); ++k) {
      const Cell& t = targets[k];
      EXPECT_GE(early.cost(t.row, t.col), full.cost(t.row, t.col));
      if (full.cost(t.row, t.col) + offsets[k] <= best + tie) {
        EXPECT_DOUBLE_EQ(early.cost(t.row, t.col), full.cost(t.row, t.col))
            << "trial " << trial << ", target " << k << " ties the best and must be exact";
      }
    }
    const auto reached = [](const DijkstraResult& d) {
      return (d.cost.array() < std::numeric_limits<double>::infinity()).count();
    };
    fewer += reached(early) < reached(full);
  }
  EXPECT_GE(fewer, 10) << "the early stop settles fewer cells in most small-offset trials";
  const Grid cost = Grid::Zero(4, 4);
  const MaskGrid lethal = MaskGrid::Constant(4, 4, false);
  EXPECT_THROW(gridDijkstra(cost, lethal, {0, 0}, 1.0, 1.0, {{1, 1}}, 0.0, nullptr, {1.0, 2.0}),
               std::invalid_argument);
  EXPECT_THROW(gridDijkstra(cost, lethal, {0, 0}, 1.0, 1.0, {{1, 1}}, 0.0, nullptr, {-1.0}),
               std::invalid_argument);
}

TEST(GridDijkstra, BadInputThrows) {
  const Grid cost = Grid::Zero(4, 4);
  const MaskGrid lethal = MaskGrid::Constant(4, 4, false);
  EXPECT_THROW(gridDijkstra(cost, lethal, {4, 0}, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(gridDijkstra(cost, MaskGrid::Constant(3, 4, false), {0, 0}, 1.0, 1.0),
               std::invalid_argument);
  Grid negative = cost;
  negative(1, 1) = -1.f;
  EXPECT_THROW(gridDijkstra(negative, lethal, {0, 0}, 1.0, 1.0), std::invalid_argument);
}

TEST(ArcCells, LieOnTheCircleWithinTheAngle) {
  const std::vector<Cell> a1 = arcCells(kN, kN, kRobot, goalAt(0), 4.5, kRes, -1.0, M_PI / 4);
  ASSERT_FALSE(a1.empty());
  for (const Cell& c : a1) {
    EXPECT_NEAR(std::hypot(c.row - kRobot.row, c.col - kRobot.col), 9.0, 0.5 + 1e-9);
    EXPECT_LE(std::abs(angleFromAhead(c)), 45.0 + 1e-9);
  }
  const std::vector<Cell> a2 = arcCells(kN, kN, kRobot, goalAt(0), 4.5, kRes, M_PI / 4, M_PI / 2);
  for (const Cell& c : a2) {
    EXPECT_GT(std::abs(angleFromAhead(c)), 45.0);
    EXPECT_LE(std::abs(angleFromAhead(c)), 90.0 + 1e-9);
  }
  EXPECT_NEAR(static_cast<double>(a2.size()), static_cast<double>(a1.size()), 4.0);
}

TEST(WaypointSelector, WallWithOneGapIsPassedThroughTheGap) {
  const Grid cost = Grid::Zero(kN, kN);
  MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  lethal.row(15).setConstant(true);                          // a wall 5 cells ahead ...
  lethal(15, 26) = lethal(15, 27) = lethal(15, 28) = false;  // ... with a 1.5 m gap on the right
  const WaypointResult w = selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), fixedRadius(4.5));
  ASSERT_EQ(w.status, WaypointStatus::kArc) << w.message;
  expectConnected(w.path, lethal);
  EXPECT_NE(std::find(w.path.begin(), w.path.end(), Cell{15, 27}), w.path.end())
      << "the least-cost path crosses the wall in the middle of its gap (inflation 0.55 m)";
  EXPECT_LT(w.waypoint.row, 15) << "the waypoint lies beyond the wall";
  EXPECT_GT(w.waypoint.col, kRobot.col) << "on the side of the gap";
  EXPECT_NEAR(std::hypot(w.waypoint.row - 20, w.waypoint.col - 20), 9.0, 0.5 + 1e-9);
}

// Cost 80 everywhere but two mirror-image zero-cost corridors at +-30 degrees: their arc cells
// tie in cost, and the distance to the goal (Eq. 14) decides.
Grid twoCorridors() {
  Grid cost = Grid::Constant(kN, kN, 80.f);
  for (int r = 0; r < kN; ++r) {
    for (int c = 0; c < kN; ++c) {
      const double ahead = kRobot.row - r, right = c - kRobot.col;
      for (const double a : {30.0, -30.0}) {
        const double s = std::sin(a * M_PI / 180), co = std::cos(a * M_PI / 180);
        const double along = ahead * co + right * s, across = -ahead * s + right * co;
        if (along >= -1 && std::abs(across) <= 1.0) cost(r, c) = 0.f;
      }
    }
  }
  return cost;
}

TEST(WaypointSelector, EqualCostArcsAreDecidedByTheDistanceToTheGoal) {
  const Grid cost = twoCorridors();
  const MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  const WaypointResult right =
      selectWaypoint(cost, lethal, kRes, kRobot, goalAt(3), fixedRadius(4.5));
  const WaypointResult left =
      selectWaypoint(cost, lethal, kRes, kRobot, goalAt(-3), fixedRadius(4.5));
  ASSERT_EQ(right.status, WaypointStatus::kArc);
  ASSERT_EQ(left.status, WaypointStatus::kArc);
  EXPECT_DOUBLE_EQ(right.path_cost, left.path_cost) << "mirror images cost the same";
  EXPECT_NEAR(angleFromAhead(right.waypoint), 30.0, 7.0);
  EXPECT_NEAR(angleFromAhead(left.waypoint), -30.0, 7.0);
  EXPECT_EQ(right.waypoint.row, left.waypoint.row);
  EXPECT_EQ(right.waypoint.col - kRobot.col, kRobot.col - left.waypoint.col);
}

TEST(WaypointSelector, AProgressWeightTradesPathCostForTheDistanceLeftToTheGoal) {
  // Cost 5 everywhere but a free corridor 40 degrees off the goal direction: the paper's least
  // path cost takes the corridor; a growing progress weight turns the waypoint towards the goal.
  Grid cost = Grid::Constant(kN, kN, 5.f);
  for (int r = 0; r < kN; ++r) {
    for (int c = 0; c < kN; ++c) {
      const double ahead = kRobot.row - r, right = c - kRobot.col;
      const double s = std::sin(40 * M_PI / 180), co = std::cos(40 * M_PI / 180);
      if (ahead * co + right * s >= -1 && std::abs(-ahead * s + right * co) <= 1.0)
        cost(r, c) = 0.f;
    }
  }
  const MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  WaypointParams p = fixedRadius(4.5);
  std::vector<double> angles;
  std::vector<double> path_costs;
  for (const double w : {0.0, 10.0, 50.0, 1000.0}) {
    p.progress_weight = w;
    const WaypointResult r = selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), p);
    ASSERT_EQ(r.status, WaypointStatus::kArc) << w;
    angles.push_back(angleFromAhead(r.waypoint));
    path_costs.push_back(r.path_cost);
  }
  EXPECT_NEAR(angles.front(), 40.0, 7.0) << "the paper: least path cost, along the corridor";
  // Progress outweighs the cost: the arc cell nearest the goal (the ring is a cell thick, so
  // a cell of the outer edge 18 deg off ahead lies as near the goal as the one straight ahead).
  EXPECT_LT(angles.back(), 20.0);
  for (std::size_t i = 1; i < angles.size(); ++i) {
    EXPECT_LE(angles[i], angles[i - 1]) << "the waypoint turns towards the goal monotonically";
    EXPECT_GE(path_costs[i], path_costs[i - 1]) << "paying more path cost for it";
  }
  EXPECT_LT(angles[2], angles[0] - 5.0);
}

TEST(WaypointSelector, WithAProgressWeightTheEarlyStopPicksWhatTheFullSearchPicks) {
  // Random maps without lethal cells (so the search's blocked mask is all free, as below): the
  // waypoint, its path cost and its ties are what the full search's costs give.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    const Grid cost = randomCost(kN, rng);
    const MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
    WaypointParams p;  // the defaults: progress_weight > 0, adaptive radius
    p.progress_weight = trial % 3 == 0 ? 5.0 : 20.0 * (trial % 3);
    const Eigen::Vector2d goal = goalAt(12.0 * trial, 45.0);  // outside the grid
    const WaypointResult w = selectWaypoint(cost, lethal, kRes, kRobot, goal, p);
    ASSERT_EQ(w.status, WaypointStatus::kArc) << trial;
    const DijkstraResult full = gridDijkstra(cost, lethal, kRobot, kRes, p.distance_weight);
    const auto score = [&](const Cell& c) {
      return full.cost(c.row, c.col) +
             p.progress_weight * kRes * std::hypot(goal.x() - c.row, goal.y() - c.col);
    };
    double best = std::numeric_limits<double>::infinity();
    for (const Cell& c : w.candidates) best = std::min(best, score(c));
    Cell expected{-1, -1};
    double nearest = std::numeric_limits<double>::infinity();
    for (const Cell& c : w.candidates) {
      const double to_goal = std::hypot(goal.x() - c.row, goal.y() - c.col);
      if (score(c) <= best + p.tie_tolerance && to_goal < nearest) {
        nearest = to_goal;
        expected = c;
      }
    }
    EXPECT_EQ(w.waypoint, expected) << "trial " << trial;
    EXPECT_DOUBLE_EQ(w.path_cost, full.cost(expected.row, expected.col)) << "trial " << trial;
  }
}

TEST(WaypointSelector, BlockedArcFallsBackToTheWidenedArcOnly) {
  const Grid cost = Grid::Zero(kN, kN);
  MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  for (int r = 0; r < kN; ++r) {  // a lethal cone over +-50 degrees ahead, from 3 cells out
    for (int c = 0; c < kN; ++c) {
      const Cell cell{r, c};
      if (std::hypot(r - 20, c - 20) >= 3 && std::abs(angleFromAhead(cell)) <= 50) {
        lethal(r, c) = true;
      }
    }
  }
  const WaypointResult w = selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), fixedRadius(4.5));
  ASSERT_EQ(w.status, WaypointStatus::kWidenedArc) << w.message;
  const double angle = std::abs(angleFromAhead(w.waypoint));
  EXPECT_GT(angle, 45.0);
  EXPECT_LE(angle, 90.0);
  expectConnected(w.path, lethal);
  for (const Cell& c : w.candidates) EXPECT_GT(std::abs(angleFromAhead(c)), 45.0);
}

TEST(WaypointSelector, WalledOffGoalSideFallsBackToTheRestOfTheCircle) {
  const Grid cost = Grid::Zero(kN, kN);
  MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  for (int r = 0; r < kN; ++r) {  // a lethal cone over +-100 degrees ahead, from 3 cells out
    for (int c = 0; c < kN; ++c) {
      if (std::hypot(r - 20, c - 20) >= 3 && std::abs(angleFromAhead({r, c})) <= 100) {
        lethal(r, c) = true;
      }
    }
  }
  const WaypointResult w = selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), fixedRadius(4.5));
  ASSERT_EQ(w.status, WaypointStatus::kRearArc) << w.message;
  EXPECT_TRUE(w.ok());
  EXPECT_GT(std::abs(angleFromAhead(w.waypoint)), 100.0);
  expectConnected(w.path, lethal);
  for (const Cell& c : w.candidates) EXPECT_GT(std::abs(angleFromAhead(c)), 90.0);
}

TEST(WaypointSelector, InflationClosesGapsNarrowerThanTheRobot) {
  const Grid cost = Grid::Zero(kN, kN);
  MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  lethal.row(15).setConstant(true);
  lethal(15, 27) = false;  // a 0.5 m gap: too narrow for a 0.55 m inflation radius
  const WaypointResult w = selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), fixedRadius(4.5));
  EXPECT_NE(w.status, WaypointStatus::kArc) << "nothing beyond the wall is reachable";
  const MaskGrid grown = inflateLethal(lethal, 0.55, kRes);
  EXPECT_TRUE(grown(15, 27) && grown(14, 20) && grown(16, 0));
  EXPECT_FALSE(grown(13, 20));
  WaypointParams thin = fixedRadius(4.5);
  thin.inflation_radius = 0.0;
  EXPECT_EQ(selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), thin).status,
            WaypointStatus::kArc);
}

TEST(WaypointSelector, EnclosedRobotHasNoSafeWaypoint) {
  const Grid cost = Grid::Zero(kN, kN);
  MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  for (int r = 0; r < kN; ++r) {
    for (int c = 0; c < kN; ++c) {
      const double d = std::hypot(r - 20, c - 20);
      if (d >= 3 && d < 4.5) lethal(r, c) = true;  // a closed lethal ring
    }
  }
  const WaypointResult w = selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), fixedRadius(4.5));
  EXPECT_EQ(w.status, WaypointStatus::kNoSafeWaypoint);
  EXPECT_FALSE(w.ok());
  EXPECT_TRUE(w.path.empty());
  EXPECT_FALSE(w.message.empty());
  const WaypointResult all = selectWaypoint(cost, MaskGrid::Constant(kN, kN, true), kRes, kRobot,
                                            goalAt(0), WaypointParams{});
  EXPECT_EQ(all.status, WaypointStatus::kNoSafeWaypoint);
}

TEST(WaypointSelector, ARobotInTheInflationOfLethalCellsMayLeaveIt) {
  const Grid cost = Grid::Zero(kN, kN);
  MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  lethal(20, 21) = lethal(20, 19) = lethal(19, 20) = true;  // right, left and ahead
  const MaskGrid grown = inflateLethal(lethal, 0.55, kRes);
  int free_neighbours = 0;
  for (int dr = -1; dr <= 1; ++dr) {
    for (int dc = -1; dc <= 1; ++dc) free_neighbours += (dr || dc) && !grown(20 + dr, 20 + dc);
  }
  ASSERT_EQ(free_neighbours, 0) << "every neighbour lethal or inflated";
  const WaypointResult w = selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), fixedRadius(4.5));
  ASSERT_TRUE(w.ok()) << w.message;
  expectConnected(w.path, lethal);
}

TEST(WaypointSelector, PathTiltForbidsMovesThatRollTooFarAlongASideSlope) {
  // A 28 deg plane rising to the robot's left (decreasing column): straight ahead rolls 28 deg,
  // beyond the 25 deg limits; a diagonal move rolls and pitches about 20 deg each.
  const CellMapping m = CellMapping::headingAligned(kN - 1, kRes);  // 40 x 40 placement ...
  Grid e(kN, kN);  // ... read on the 41 x 41 grid: cell (r, c) lies where the mapping says
  for (int r = 0; r < kN; ++r) {
    for (int c = 0; c < kN; ++c)
      e(r, c) = static_cast<float>(std::tan(28.0 * M_PI / 180) * m.centreOf({r, c}).y());
  }
  const Grid cost = Grid::Zero(kN, kN);
  const MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  PathTilt tilt;
  tilt.elevation = &e;
  tilt.mapping = m;
  tilt.roll_limit = tilt.pitch_limit = 25.0 * M_PI / 180;
  const WaypointParams p = fixedRadius(4.5);
  const auto straight_moves = [](const std::vector<Cell>& path) {
    int n = 0;
    for (std::size_t i = 1; i < path.size(); ++i) {
      n += path[i].row != path[i - 1].row && path[i].col == path[i - 1].col;
    }
    return n;
  };
  const WaypointResult blind = selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), p);
  ASSERT_EQ(blind.status, WaypointStatus::kArc);
  EXPECT_GT(straight_moves(blind.path), 5) << "without the elevation: straight ahead";
  const WaypointResult judged = selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), p, &tilt);
  ASSERT_EQ(judged.status, WaypointStatus::kArc) << judged.message;
  expectConnected(judged.path, lethal);
  EXPECT_LE(straight_moves(judged.path), 1) << "only out of the robot's own cell";
  tilt.weight = 100.0;  // a cost on the diagonals too: the path gets no cheaper
  EXPECT_GT(selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), p, &tilt).path_cost,
            judged.path_cost);
}

TEST(WaypointSelector, GoalInsideTheMapIsPlannedToDirectly) {
  const Grid cost = Grid::Zero(kN, kN);
  MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  const Eigen::Vector2d goal(8.0, 25.2);
  const WaypointResult w = selectWaypoint(cost, lethal, kRes, kRobot, goal, WaypointParams{});
  ASSERT_EQ(w.status, WaypointStatus::kGoal);
  EXPECT_EQ(w.waypoint, (Cell{8, 25}));
  expectConnected(w.path, lethal);
  // Enclose the goal: it becomes unreachable and the arc is used instead.
  for (int r = 6; r <= 10; ++r) {
    for (int c = 23; c <= 27; ++c) lethal(r, c) = (r == 6 || r == 10 || c == 23 || c == 27);
  }
  EXPECT_EQ(selectWaypoint(cost, lethal, kRes, kRobot, goal, WaypointParams{}).status,
            WaypointStatus::kArc);
}

TEST(WaypointSelector, AGoalInALethalCellGivesTheNearestReachableCell) {
  const Grid cost = Grid::Zero(kN, kN);
  MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  for (int r = 5; r <= 11; ++r) {
    for (int c = 22; c <= 28; ++c) lethal(r, c) = true;  // a block round the goal
  }
  const Eigen::Vector2d goal(8.0, 25.0);
  WaypointParams p;
  p.inflation_radius = 0.0;  // the nearest free cells are the block's neighbours
  const WaypointResult w = selectWaypoint(cost, lethal, kRes, kRobot, goal, p);
  ASSERT_EQ(w.status, WaypointStatus::kNearestToGoal) << w.message;
  EXPECT_TRUE(w.ok());
  EXPECT_EQ(w.message, "the goal lies in a lethal cell");
  // The block's edge is 4 cells from the goal: the nearest free cell is (12, 25), on the
  // robot's side, or one of the other three mid-edges; every one is 4 cells away.
  EXPECT_DOUBLE_EQ(std::hypot(w.waypoint.row - goal.x(), w.waypoint.col - goal.y()), 4.0);
  EXPECT_EQ(w.waypoint, (Cell{12, 25})) << "ties: the cheaper path";
  expectConnected(w.path, lethal);
  // A free goal is planned to as before.
  lethal(8, 25) = false;
  lethal(9, 25) = lethal(10, 25) = lethal(11, 25) = false;  // and a way in
  EXPECT_EQ(selectWaypoint(cost, lethal, kRes, kRobot, goal, p).status, WaypointStatus::kGoal);
}

TEST(WaypointSelector, AdaptiveRadiusGrowsOnFlatGroundAndShrinksOnRoughGround) {
  const MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  WaypointParams p;  // k1 2 m, k2 50, radius in [2, 4.5] m
  const WaypointResult flat =
      selectWaypoint(Grid::Constant(kN, kN, 5.f), lethal, kRes, kRobot, goalAt(0), p);
  const WaypointResult rough =
      selectWaypoint(Grid::Constant(kN, kN, 100.f), lethal, kRes, kRobot, goalAt(0), p);
  EXPECT_DOUBLE_EQ(flat.r_explore, 4.5);   // 2 + 50 / 5 = 12, clamped
  EXPECT_DOUBLE_EQ(rough.r_explore, 2.5);  // 2 + 50 / 100
  EXPECT_DOUBLE_EQ(rough.mean_cost, 100.0);
  EXPECT_DOUBLE_EQ(explorationRadius(0.0, 10.0, p), 4.5);  // zero mean: the largest circle
  EXPECT_DOUBLE_EQ(explorationRadius(50.0, 3.0, p), 3.0);  // never beyond the sensing radius
  EXPECT_NEAR(std::hypot(rough.waypoint.row - 20, rough.waypoint.col - 20), 5.0, 0.5 + 1e-9);
}

TEST(WaypointSelector, BadInputGivesAStatusNotACrash) {
  const Grid cost = Grid::Zero(kN, kN);
  const MaskGrid lethal = MaskGrid::Constant(kN, kN, false);
  const WaypointParams p;
  EXPECT_EQ(selectWaypoint(cost, lethal, kRes, kRobot, {std::nan(""), 0.0}, p).status,
            WaypointStatus::kInvalidInput);
  EXPECT_EQ(selectWaypoint(cost, lethal, kRes, {50, 3}, goalAt(0), p).status,
            WaypointStatus::kInvalidInput);
  EXPECT_EQ(selectWaypoint(Grid(0, 0), MaskGrid(0, 0), kRes, kRobot, goalAt(0), p).status,
            WaypointStatus::kInvalidInput);
  Grid nan_cost = cost;
  nan_cost(3, 3) = std::nanf("");
  const WaypointResult w = selectWaypoint(nan_cost, lethal, kRes, kRobot, goalAt(0), p);
  EXPECT_EQ(w.status, WaypointStatus::kInvalidInput);
  EXPECT_NE(w.message.find("non-finite"), std::string::npos);
  WaypointParams bad;
  bad.min_radius = 5.0;  // > max_radius
  EXPECT_NE(selectWaypoint(cost, lethal, kRes, kRobot, goalAt(0), bad).message.find("min_radius"),
            std::string::npos);
  EXPECT_STREQ(toString(WaypointStatus::kNoSafeWaypoint), "no_safe_waypoint");
}

}  // namespace
}  // namespace terp_local_planner
