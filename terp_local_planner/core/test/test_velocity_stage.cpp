#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include "golden_tolerance.h"
#include "terp_common/torchscript_module.h"
#include "terp_local_planner/critics/goal_distance_critic.h"
#include "terp_local_planner/critics/obstacle_critic.h"
#include "terp_local_planner/critics/path_distance_critic.h"
#include "terp_local_planner/critics/terrain_cost_critic.h"
#include "terp_local_planner/velocity_stage.h"

namespace terp_local_planner {
namespace {

using terp_common::ModelLoadError;

std::string fixture(const std::string& name) {
  return std::string(TERP_FIXTURE_DIR) + "/" + name;
}

std::vector<float> readValues(const std::string& path) {
  std::ifstream in(path);
  std::vector<float> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    float v;
    while (s >> v) out.push_back(v);
  }
  return out;
}

// A flat, free 40 x 40 map in the robot frame (TERP's heading-aligned grid, 0.5 m cells).
struct Scene {
  Grid cost = Grid::Zero(40, 40);
  MaskGrid lethal = MaskGrid::Constant(40, 40, false);
  CriticContext context() const {
    CriticContext c;
    c.map.cost = &cost;
    c.map.lethal = &lethal;
    c.map.mapping = CellMapping::headingAligned(40, 0.5);
    c.waypoint = {4.0, 0.0};
    return c;
  }
};

TEST(DynamicWindow, SamplesSpanTheClippedWindowVMajor) {
  VelocityParams p;  // 12 x 12, acc 1.0 m/s^2 and 3.2 rad/s^2 over 0.1 s
  const auto s = dynamicWindowSamples(0.3, 0.0, p);
  ASSERT_EQ(s.size(), 144u);
  EXPECT_DOUBLE_EQ(s.front().first, 0.2);
  EXPECT_DOUBLE_EQ(s.back().first, 0.4);
  EXPECT_DOUBLE_EQ(s.front().second, -0.32);
  EXPECT_DOUBLE_EQ(s[11].second, 0.32);
  EXPECT_DOUBLE_EQ(s[11].first, 0.2) << "v major: the first 12 samples share v";
  const auto clipped = dynamicWindowSamples(0.64, 0.39, p);
  for (const auto& [v, w] : clipped) {
    EXPECT_LE(v, p.max_v);
    EXPECT_GE(v, 0.54 - 1e-12);
    EXPECT_LE(w, p.max_omega);
  }
}

TEST(Rollout, StraightLineAndArc) {
  VelocityParams p;  // 1.5 s at 0.1 s
  const Trajectory line = rollout(RobotState{1, 2, 0, 0, 0}, 0.5, 0.0, p);
  ASSERT_EQ(line.poses.size(), 15u);
  EXPECT_NEAR(line.poses.back().x(), 1.75, 1e-12);
  EXPECT_NEAR(line.poses.back().y(), 2.0, 1e-12);
  const Trajectory arc = rollout(RobotState{}, 0.4, 0.4, p);  // radius 1 m about (0, 1)
  for (const auto& q : arc.poses) EXPECT_NEAR(std::hypot(q.x(), q.y() - 1.0), 1.0, 1e-12);
  EXPECT_NEAR(arc.poses.back().z(), 0.6, 1e-12);
}

TEST(Critics, EachScoresOneThing) {
  Scene scene;
  CriticContext c = scene.context();
  Trajectory t;
  t.poses = {{1.0, 0.0, 0.0}, {2.0, 0.0, 0.0}};
  EXPECT_DOUBLE_EQ(GoalDistanceCritic(1.0).score(t, c), 2.0);
  c.path = {{0.0, 1.0}, {4.0, 1.0}};
  EXPECT_DOUBLE_EQ(PathDistanceCritic(1.0).score(t, c), 1.0);
  scene.cost.setConstant(50.f);
  TerrainCostCritic terrain(1.0);
  terrain.prepare(c, RobotState{});
  EXPECT_DOUBLE_EQ(terrain.score(t, c), 0.5);
  scene.lethal(c.map.mapping.cellOf({2.0, 0.0}).row, c.map.mapping.cellOf({2.0, 0.0}).col) = true;
  EXPECT_LT(terrain.score(t, c), 0.0) << "a lethal cell is infeasible";
  scene.lethal.setConstant(false);
  scene.lethal(c.map.mapping.cellOf({2.0, 0.5}).row, c.map.mapping.cellOf({2.0, 0.5}).col) = true;
  EXPECT_LT(terrain.score(t, c), 0.0) << "a lethal cell under the footprint is infeasible";
  c.robot_radius = 0.2;
  terrain.prepare(c, RobotState{});
  EXPECT_DOUBLE_EQ(terrain.score(t, c), 0.5) << "a smaller footprint misses it";
  c.robot_radius = 0.55;
  scene.lethal.setConstant(false);
  const Cell diagonal = c.map.mapping.cellOf({2.5, 0.5});  // centre 0.71 m away, square 0.35 m
  scene.lethal(diagonal.row, diagonal.col) = true;
  terrain.prepare(c, RobotState{});
  EXPECT_LT(terrain.score(t, c), 0.0) << "the disc overlaps the square of a diagonal neighbour";
  c.robot_radius = 0.55;
  Trajectory outside;
  outside.poses = {{30.0, 0.0, 0.0}};
  EXPECT_LT(terrain.score(outside, c), 0.0) << "leaving the map is infeasible";
  c.obstacles = makeObstacleFrames({{{2.0, 0.5}}}, {0.0, 0.0});
  c.robot_radius = 0.3;
  EXPECT_DOUBLE_EQ(ObstacleCritic(1.0).score(t, c), 2.0);  // 1 / 0.5 m
  c.robot_radius = 0.6;
  EXPECT_LT(ObstacleCritic(1.0).score(t, c), 0.0) << "closer than the radius collides";
}

TEST(Critics, ARobotBesideALethalCellMayTurnAndLeaveButNotCloseIn) {
  Scene scene;
  CriticContext c = scene.context();
  const Cell ahead = c.map.mapping.cellOf({0.5, 0.0});  // the next cell ahead: under the footprint
  scene.lethal(ahead.row, ahead.col) = true;
  TerrainCostCritic terrain(1.0);
  terrain.prepare(c, RobotState{});
  EXPECT_TRUE(terrain.startCovered());
  EXPECT_DOUBLE_EQ(terrain.lethalDistance({0.0, 0.0}, c), 0.5);
  VelocityParams p;
  EXPECT_GE(terrain.score(rollout(RobotState{}, 0.0, 0.4, p), c), 0.0) << "turning in place";
  Trajectory away, closer;
  away.poses = {{-0.2, 0.0, M_PI}, {-0.6, 0.0, M_PI}};
  closer.poses = {{0.05, 0.0, 0.0}};  // 5 cm nearer to the cell's centre
  EXPECT_GE(terrain.score(away, c), 0.0) << "driving away";
  EXPECT_LT(terrain.score(closer, c), 0.0) << "driving onto it";
  terrain.prepare(c, RobotState{-2.0, 0.0, 0.0, 0.0, 0.0});  // from a clear start, as before
  EXPECT_FALSE(terrain.startCovered());
  EXPECT_LT(terrain.score(away, c), 0.0) << "no lethal cell under the footprint at all";
}

// A critic that rules out turning left, to show how the scorer treats an extra critic.
class NoLeftTurnCritic : public TrajectoryCritic {
 public:
  using TrajectoryCritic::TrajectoryCritic;
  std::string name() const override { return "no_left_turn"; }
  double score(const Trajectory& t, const CriticContext&) const override {
    return t.omega > 0 ? -1.0 : 0.25;
  }
  double infeasibleCost() const override { return 2.0; }
};

TEST(TrajectoryScorer, SumsWeightedCriticsByColumnAndAnyNegativeIsInfeasible) {
  VelocityParams p;
  p.goal_scale = 2.0;
  p.path_scale = 0.5;
  p.terrain_scale = 3.0;
  p.obstacle_scale = 0.25;
  auto critics = makeCritics(p);
  std::vector<std::string> names;
  for (const auto& c : critics) names.push_back(c->name());
  EXPECT_EQ(names, (std::vector<std::string>{"goal_distance", "path_distance", "terrain_cost",
                                             "obstacle", "tilt"}));
  critics.push_back(std::make_unique<NoLeftTurnCritic>(4.0));
  TrajectoryScorer scorer(std::move(critics));
  Scene scene;
  scene.cost.setConstant(50.f);
  CriticContext c = scene.context();
  c.path = {{0.0, 1.0}, {4.0, 1.0}};
  c.obstacles = makeObstacleFrames({{{2.0, 0.5}}}, {0.0, 0.0});
  c.robot_radius = 0.3;
  scorer.prepare(c, RobotState{});
  Trajectory t;
  t.poses = {{1.0, 0.0, 0.0}, {2.0, 0.0, 0.0}};
  TrajectoryScore s = scorer.score(t, c);
  EXPECT_TRUE(s.feasible);
  // goal 2 m, path 1 m, terrain 0.5, no-left-turn 0.25; obstacle 1 / 0.5 m.
  EXPECT_DOUBLE_EQ(s.goal_cost, 2.0 * 2.0 + 0.5 * 1.0 + 3.0 * 0.5 + 4.0 * 0.25);
  EXPECT_DOUBLE_EQ(s.total, s.goal_cost + 0.25 * 2.0);
  t.omega = 0.1;
  s = scorer.score(t, c);
  EXPECT_FALSE(s.feasible);
  EXPECT_DOUBLE_EQ(s.goal_cost, 2.0 * 2.0 + 0.5 * 1.0 + 3.0 * 0.5 + 4.0 * 2.0);
  c.robot_radius = 0.6;  // the obstacle now collides: it counts with kCollisionCost
  t.omega = 0.0;
  scorer.prepare(c, RobotState{});
  s = scorer.score(t, c);
  EXPECT_FALSE(s.feasible);
  EXPECT_DOUBLE_EQ(s.total, s.goal_cost + 0.25 * kCollisionCost);
}

TEST(ObstacleFrame, EarlyStoppingClearanceIsExact) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-8.0, 8.0);
  std::vector<Eigen::Vector2d> points(200);
  for (auto& p : points) p = {u(rng), u(rng)};
  VelocityParams vp;
  for (const Eigen::Vector2d centre : {Eigen::Vector2d(0, 0), Eigen::Vector2d(5, -3)}) {
    const ObstacleFrame frame(points, centre);
    for (double w = -0.4; w <= 0.4; w += 0.2) {
      const Trajectory t = rollout(RobotState{0.5, 0.2, 0.3, 0, 0}, 0.6, w, vp);
      double brute = std::numeric_limits<double>::infinity();
      for (const auto& q : points) {
        for (const auto& pose : t.poses) brute = std::min(brute, (pose.head<2>() - q).norm());
      }
      EXPECT_DOUBLE_EQ(frame.clearance(t), brute);
    }
  }
  EXPECT_TRUE(std::isinf(ObstacleFrame({}, {0, 0}).clearance(rollout(RobotState{}, 0.5, 0, vp))));
}

TEST(DwaRlObservation, SortedAndNormalisedAsComputedByHand) {
  Scene scene;
  CriticContext c = scene.context();
  c.waypoint = {10.0, 0.0};
  c.robot_radius = 0.1;
  c.obstacles = makeObstacleFrames({{{1.0, 1.0}}, {{1.0, -1.0}}}, {0.0, 0.0});  // newest first
  VelocityParams p;
  p.v_samples = p.omega_samples = 2;
  p.obstacle_frames = 2;
  p.sim_time = 1.0;
  p.sim_dt = 0.5;
  p.goal_scale = 2.4;
  p.path_scale = 0.0;
  p.terrain_scale = 0.0;
  p.obstacle_scale = 0.5;
  VelocityStage stage(p);
  const VelocityCommand cmd = stage.compute(RobotState{0, 0, 0, 0.5, 0.0}, c);
  ASSERT_EQ(cmd.status, VelocityStatus::kOk) << cmd.message;

  // By hand: samples (v, w) in {0.4, 0.6} x {-0.32, 0.32}; two poses at t = 0.5 and 1.0 s on the
  // arc x = v/w sin(w t), y = v/w (1 - cos(w t)).
  const double vs[] = {0.4, 0.6}, ws[] = {-0.32, 0.32};
  double goal[4], obst[4][2], total[4];
  for (int i = 0; i < 4; ++i) {
    const double v = vs[i / 2], w = ws[i % 2];
    double clear[2] = {1e9, 1e9};
    double ex = 0, ey = 0;
    for (const double t : {0.5, 1.0}) {
      ex = v / w * std::sin(w * t);
      ey = v / w * (1 - std::cos(w * t));
      clear[0] = std::min(clear[0], std::hypot(ex - 1.0, ey - 1.0));
      clear[1] = std::min(clear[1], std::hypot(ex - 1.0, ey + 1.0));
    }
    goal[i] = 2.4 * std::hypot(ex - 10.0, ey);
    obst[i][0] = 1.0 / clear[0];
    obst[i][1] = 1.0 / clear[1];
    total[i] = goal[i] + 0.5 * obst[i][0];
  }
  std::vector<int> order(4);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return total[a] < total[b]; });
  const double max_goal = *std::max_element(goal, goal + 4);

  const DwaRlObservation& o = cmd.observation;
  ASSERT_EQ(o.samples, 4);
  ASSERT_EQ(o.frames, 2);
  EXPECT_EQ(o.order, order);
  for (int row = 0; row < 4; ++row) {
    const int i = order[row];
    for (int j = 0; j < 2; ++j) {
      EXPECT_FLOAT_EQ(o.at(row, j, 0), static_cast<float>(vs[i / 2]));
      EXPECT_FLOAT_EQ(o.at(row, j, 1), static_cast<float>(ws[i % 2]));
      EXPECT_NEAR(o.at(row, j, 2), std::min(1.0, c.robot_radius * obst[i][j]), 1e-6);
      EXPECT_NEAR(o.at(row, j, 3), goal[i] / max_goal, 1e-6);
      EXPECT_EQ(o.at(row, j, 4), o.at(row, 0, 4));  // one value per row
    }
    EXPECT_NEAR(o.total[row], total[i], 1e-9);
    EXPECT_TRUE(o.feasible[row]);
  }
  // The classic choice is the cheapest row: the sample of order[0].
  EXPECT_EQ(cmd.sample, order[0]);
  EXPECT_DOUBLE_EQ(cmd.v, vs[order[0] / 2]);
}

TEST(DwaRlObservation, ProximityIsOneInsideTheRobotRadiusAndZeroWithoutObstacles) {
  Scene scene;
  CriticContext c = scene.context();
  c.waypoint = {10.0, 0.0};
  c.robot_radius = 0.5;
  // Newest frame: a point 0.2 m ahead, inside the radius of every rollout; older frame empty.
  c.obstacles = makeObstacleFrames({{{0.2, 0.0}}, {}}, {0.0, 0.0});
  VelocityParams p;
  p.v_samples = p.omega_samples = 3;
  p.obstacle_frames = 2;
  const VelocityCommand cmd = VelocityStage(p).compute(RobotState{0, 0, 0, 0.3, 0.0}, c);
  EXPECT_EQ(cmd.status, VelocityStatus::kNoFeasibleSample);
  const DwaRlObservation& o = cmd.observation;
  ASSERT_EQ(o.samples, 9);
  for (int row = 0; row < o.samples; ++row) {
    EXPECT_FLOAT_EQ(o.at(row, 0, 2), 1.f);
    EXPECT_FLOAT_EQ(o.at(row, 1, 2), 0.f);
    EXPECT_FALSE(o.feasible[row]);
  }
}

TEST(MovingObstacles, ClustersTakeTheirCentroidsDisplacement) {
  // Two small obstacles (3 points each) and a 4 m wall, 0.5 s apart: one moved (+0.25, 0), one
  // (0, -0.1); the wall's visible part shifted, but walls are held still.
  auto blob = [](double x, double y) {
    return std::vector<Eigen::Vector2d>{{x, y}, {x + 0.1, y}, {x, y + 0.1}};
  };
  std::vector<Eigen::Vector2d> older = blob(2.0, 1.0), newest = blob(2.25, 1.0);
  for (const auto& p : blob(-1.0, 3.0)) older.push_back(p);
  for (const auto& p : blob(-1.0, 2.9)) newest.push_back(p);
  for (int k = 0; k <= 20; ++k) {
    older.emplace_back(5.0, -2.0 + 0.2 * k);
    newest.emplace_back(5.0, -1.8 + 0.2 * k);
  }
  newest.emplace_back(0.0, -4.0);  // new, unmatched: still
  VelocityParams p;
  const MovingPoints m = estimateMotion(newest, older, 0.5, p);
  ASSERT_EQ(m.points.size(), newest.size());
  for (std::size_t i = 0; i < newest.size(); ++i) {
    const Eigen::Vector2d expected = i < 3   ? Eigen::Vector2d(0.5, 0.0)
                                     : i < 6 ? Eigen::Vector2d(0.0, -0.2)
                                             : Eigen::Vector2d::Zero();
    EXPECT_NEAR((m.velocities[i] - expected).norm(), 0.0, 1e-9) << "point " << i;
  }
  // A displacement beyond max_obstacle_speed * age + cluster_gap (0.2 m) is not matched; a zero
  // age or an empty older frame gives no motion.
  p.max_obstacle_speed = 0.1;
  p.cluster_gap = 0.15;
  EXPECT_EQ(estimateMotion(newest, older, 0.5, p).velocities[0], Eigen::Vector2d::Zero());
  EXPECT_EQ(estimateMotion(newest, older, 0.0, VelocityParams{}).velocities[0],
            Eigen::Vector2d::Zero());
  EXPECT_EQ(estimateMotion(newest, {}, 0.5, VelocityParams{}).velocities[0],
            Eigen::Vector2d::Zero());
}

TEST(MovingObstacles, PredictedClearanceComparesPosesAndPointsAtTheSameTime) {
  // The robot drives along x at 1 m/s, poses every 0.5 s; a point starts at (3, 2) and moves
  // at (0, -1) m/s: at time t they are |(t, 0) - (3, 2 - t)| apart.
  Trajectory t;
  for (int k = 1; k <= 6; ++k) t.poses.emplace_back(0.5 * k, 0.0, 0.0);
  MovingPoints m;
  m.points = {{3.0, 2.0}};
  m.velocities = {{0.0, -1.0}};
  double expected = 1e9;
  for (int k = 1; k <= 6; ++k) {
    const double time = 0.5 * k;
    expected = std::min(expected, std::hypot(time - 3.0, 2.0 - time));
  }
  EXPECT_NEAR(predictedClearance(t, 0.5, m), expected, 1e-12);
  EXPECT_NEAR(expected, std::sqrt(0.5), 1e-12);  // t = 2.5 s: (2.5, 0) vs (3, -0.5)
  // Held still, the same point is 2 m from the path at best (pose (3, 0)).
  m.velocities = {{0.0, 0.0}};
  EXPECT_NEAR(predictedClearance(t, 0.5, m), 2.0, 1e-12);
  EXPECT_TRUE(std::isinf(predictedClearance(t, 0.5, MovingPoints{})));
  // Unsorted points are each compared with every pose: 6 pairs per point, counted.
  std::size_t pairs = 0;
  m.points.push_back({9.0, 9.0});
  m.velocities.push_back({0.0, 0.0});
  predictedClearance(t, 0.5, m, &pairs);
  EXPECT_EQ(pairs, 12u);
}

TEST(MovingObstacles, SortedPointsGiveTheExactPredictedClearance) {
  // Random moving points and trajectories: the sorted search (which stops early) finds the
  // same smallest distance as comparing every point with every pose, for trajectories up to
  // the sorted horizon; a longer one falls back to the full comparison.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    MovingPoints all;
    const int n = 1 + trial % 60;
    for (int i = 0; i < n; ++i) {
      all.points.emplace_back(6.0 * u(rng), 6.0 * u(rng));
      all.velocities.emplace_back(trial % 3 == 0 ? 0.0 : u(rng), u(rng));
    }
    const Eigen::Vector2d centre(0.5 * u(rng), 0.5 * u(rng));
    MovingPoints sorted = all;
    sorted.sortAround(centre, 3.0);
    ASSERT_TRUE(std::is_sorted(sorted.path_distance.begin(), sorted.path_distance.end()));
    for (const int steps : {1, 15, 30, 40}) {
      Trajectory t;
      const double v = u(rng), omega = u(rng);
      double x = centre.x(), y = centre.y(), yaw = 3.0 * u(rng);
      for (int k = 0; k < steps; ++k) {
        x += 0.1 * v * std::cos(yaw);
        y += 0.1 * v * std::sin(yaw);
        yaw += 0.1 * omega;
        t.poses.emplace_back(x, y, yaw);
      }
      std::size_t sorted_pairs = 0, all_pairs = 0;
      EXPECT_DOUBLE_EQ(predictedClearance(t, 0.1, sorted, &sorted_pairs),
                       predictedClearance(t, 0.1, all, &all_pairs))
          << "trial " << trial << ", " << steps << " steps";
      EXPECT_EQ(all_pairs, static_cast<std::size_t>(n * steps));
      EXPECT_LE(sorted_pairs, all_pairs + n);  // at most one box test per point besides
    }
  }
}

namespace {

// A trajectory of `steps` poses 0.1 s apart from `start`, driving (v, omega).
Trajectory arc(const Eigen::Vector2d& start, double yaw, double v, double omega, int steps) {
  Trajectory t;
  double x = start.x(), y = start.y();
  for (int k = 0; k < steps; ++k) {
    x += 0.1 * v * std::cos(yaw);
    y += 0.1 * v * std::sin(yaw);
    yaw += 0.1 * omega;
    t.poses.emplace_back(x, y, yaw);
  }
  return t;
}

}  // namespace

TEST(MovingObstacles, TheTrackerKeepsTheDiscsWhosePathsComeNearest) {
  // 30 single points 1 m apart on a line 1-30 m ahead, all walking left: with a cap of 8 the
  // tracker keeps the 8 whose paths come nearest the robot, in that order.
  std::vector<std::vector<Eigen::Vector2d>> raw;
  for (int k = 0; k < 10; ++k) {
    std::vector<Eigen::Vector2d> frame;
    for (int i = 0; i < 30; ++i) frame.emplace_back(30.0 - i, -0.05 * k);
    raw.push_back(frame);
  }
  const auto frames = makeObstacleFrames(raw, Eigen::Vector2d::Zero());
  VelocityParams p;
  p.max_predicted_discs = 0;
  const MovingPoints all = trackObstacles(frames, p);
  ASSERT_EQ(all.points.size(), 30u);
  p.max_predicted_discs = 8;
  const MovingPoints kept = trackObstacles(frames, p);
  ASSERT_EQ(kept.points.size(), 8u);
  ASSERT_EQ(kept.path_distance.size(), 8u);
  ASSERT_EQ(kept.sweep.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(kept.points[i], all.points[i]);
    EXPECT_NEAR(kept.points[i].x(), 1.0 + static_cast<double>(i), 1e-9);
  }
}

TEST(MovingObstacles, DiscsCoverThePointsWithinTheirRadius) {
  // Random points of three velocities (one held still): every point lies in a disc of its own
  // velocity, no disc is wider than the cover radius, and the predicted clearance to the discs
  // lies between the clearance to the points less the radius and the clearance to the points,
  // sorted or not.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::vector<Eigen::Vector2d> speeds = {{0.0, 0.0}, {0.8, -0.3}, {-0.2, 0.5}};
  for (int trial = 0; trial < 200; ++trial) {
    MovingPoints points;
    const int n = 1 + trial % 80;
    for (int i = 0; i < n; ++i) {
      points.points.emplace_back(3.0 * u(rng), 3.0 * u(rng));
      points.velocities.push_back(speeds[i % 3]);
    }
    const double cover = 0.05 + 0.2 * (trial % 4);
    const Eigen::Vector2d centre(0.5 * u(rng), 0.5 * u(rng));
    MovingPoints discs = points;
    discs.coverWithDiscs(centre, cover);
    ASSERT_EQ(discs.radii.size(), discs.points.size());
    ASSERT_LE(discs.points.size(), points.points.size());
    for (std::size_t d = 0; d < discs.points.size(); ++d) EXPECT_LE(discs.radii[d], cover);
    for (int i = 0; i < n; ++i) {
      bool inside = false;
      for (std::size_t d = 0; d < discs.points.size() && !inside; ++d) {
        inside = discs.velocities[d] == points.velocities[i] &&
                 (points.points[i] - discs.points[d]).norm() <= discs.radii[d] + 1e-12;
      }
      EXPECT_TRUE(inside) << "trial " << trial << ": point " << i << " is in no disc";
    }
    MovingPoints sorted = discs;
    sorted.sortAround(centre, 3.0);
    ASSERT_TRUE(std::is_sorted(sorted.path_distance.begin(), sorted.path_distance.end()));
    for (const int steps : {1, 15, 30}) {
      const Trajectory t = arc(centre, 3.0 * u(rng), u(rng), u(rng), steps);
      const double exact = predictedClearance(t, 0.1, points);
      const double covered = predictedClearance(t, 0.1, discs);
      EXPECT_LE(covered, exact + 1e-12) << "trial " << trial;
      EXPECT_GE(covered, exact - cover - 1e-12) << "trial " << trial;
      EXPECT_DOUBLE_EQ(predictedClearance(t, 0.1, sorted), covered) << "trial " << trial;
    }
  }
}

TEST(MovingObstacles, ACylindersHitsBecomeAFewDiscsAndTheWorkFallsWithThem) {
  // A cylinder of radius 0.3 m 1.5 m ahead, walking across at 0.5 m/s: its 40 laser hits on the
  // near half become at most 8 discs of 0.1 m, so the prediction compares a straight rollout
  // with 5 x fewer points. Radius 0 keeps every point.
  MovingPoints hits;
  for (int i = 0; i < 40; ++i) {
    const double a = M_PI / 2 + M_PI * (i + 0.5) / 40.0;  // the half facing the robot at 0
    hits.points.emplace_back(1.8 + 0.3 * std::cos(a), 0.3 * std::sin(a));
    hits.velocities.emplace_back(0.0, 0.5);
  }
  MovingPoints kept = hits;
  kept.coverWithDiscs(Eigen::Vector2d::Zero(), 0.0);
  EXPECT_EQ(kept.points, hits.points);
  EXPECT_TRUE(kept.radii.empty());
  MovingPoints discs = hits;
  discs.coverWithDiscs(Eigen::Vector2d::Zero(), 0.1);
  EXPECT_LE(discs.points.size(), 8u);
  EXPECT_GE(discs.points.size(), 4u);  // the arc is 0.94 m long: discs of 0.1 m need 4 or more
  const Trajectory straight = arc(Eigen::Vector2d::Zero(), 0.0, 0.5, 0.0, 30);
  std::size_t all_pairs = 0, disc_pairs = 0;
  const double exact = predictedClearance(straight, 0.1, hits, &all_pairs);
  const double covered = predictedClearance(straight, 0.1, discs, &disc_pairs);
  EXPECT_EQ(all_pairs, 40u * 30u);
  EXPECT_LE(disc_pairs * 5, all_pairs);
  EXPECT_LE(covered, exact);
  EXPECT_GE(covered, exact - 0.1);
}

TEST(DwaRlObservation, PredictedProximityWarnsOfACrossingObstacle) {
  // An obstacle 1.5 m ahead and 1.5 m to the right, walking left at 0.5 m/s across the robot's
  // line (frames 0.1 s apart, newest first): driving straight at 0.4-0.6 m/s, the robot meets
  // it within 3 s, so every row's predicted proximity is 1, while the clearance to every frame
  // is over 1 m.
  Scene scene;
  CriticContext c = scene.context();
  c.waypoint = {10.0, 0.0};
  c.robot_radius = 0.5;
  std::vector<std::vector<Eigen::Vector2d>> frames;
  for (int j = 0; j < 10; ++j) {
    const double y = -1.5 - 0.05 * j;  // older frames further right
    frames.push_back({{1.5, y}, {1.6, y}, {1.5, y - 0.1}});
  }
  c.obstacles = makeObstacleFrames(frames, {0.0, 0.0});
  VelocityParams p;
  p.v_samples = p.omega_samples = 3;
  p.max_omega = 0.01;  // (nearly) straight rollouts only
  const RobotState state{0, 0, 0, 0.5, 0.0};
  const DwaRlObservation o = VelocityStage(p).compute(state, c).observation;
  ASSERT_EQ(o.samples, 9);
  for (int row = 0; row < o.samples; ++row) {
    for (int j = 0; j < 10; ++j) EXPECT_LT(o.at(row, j, 2), 0.5f) << "row " << row;
    EXPECT_FLOAT_EQ(o.at(row, 0, 4), 1.f) << "row " << row;
  }
  // With one frame there is no motion: held still, the obstacle stays over 1 m away.
  c.obstacles = makeObstacleFrames({frames[0]}, {0.0, 0.0});
  const DwaRlObservation still = VelocityStage(p).compute(state, c).observation;
  for (int row = 0; row < still.samples; ++row) EXPECT_LT(still.at(row, 0, 4), 0.5f);
}

TEST(VelocityStage, ExecutedRowTrustsOnlyFeasibleChoices) {
  const std::vector<char> some = {0, 0, 1, 1};
  EXPECT_EQ(executedRow(some, 3), 3);   // feasible: obeyed
  EXPECT_EQ(executedRow(some, 1), 2);   // infeasible: the classic choice
  EXPECT_EQ(executedRow(some, -1), 2);  // out of range either way
  EXPECT_EQ(executedRow(some, 4), 2);
  EXPECT_EQ(executedRow({0, 0}, 0), -1);  // nothing feasible: stop
  EXPECT_EQ(executedRow({}, 0), -1);
}

TEST(VelocityStage, BestFeasibleRowIsTheHighestFeasibleLogit) {
  const std::vector<float> logits = {5.f, 1.f, 3.f, 2.f};
  EXPECT_EQ(bestFeasibleRow(logits, {1, 1, 1, 1}), 0);
  EXPECT_EQ(bestFeasibleRow(logits, {0, 1, 1, 1}), 2);  // the argmax masked: the next best
  EXPECT_EQ(bestFeasibleRow(logits, {0, 1, 0, 1}), 3);
  EXPECT_EQ(bestFeasibleRow(logits, {0, 0, 0, 0}), -1);  // nothing feasible
  EXPECT_EQ(bestFeasibleRow(logits, {1, 1}), -1);        // sizes differ
  EXPECT_EQ(bestFeasibleRow({2.f, 2.f, 1.f}, {1, 1, 1}), 0) << "ties: the first (classic order)";
  const float nan = std::nanf("");
  EXPECT_EQ(bestFeasibleRow({nan, -7.f, nan}, {1, 1, 1}), 1) << "a number beats NaN";
  EXPECT_EQ(bestFeasibleRow({nan, nan}, {0, 1}), 1) << "all NaN: still a feasible row";
  // Where the two rules part: the argmax (row 0) is infeasible; executedRow() would fall back
  // to the classic row (the first feasible, 1), the masked rule takes the best feasible (2).
  EXPECT_EQ(executedRow({0, 1, 1, 1}, 0), 1);
}

TEST(VelocityStage, NeverEntersALethalWallAndStopsWhenItMust) {
  Scene scene;
  const CellMapping m = CellMapping::headingAligned(40, 0.5);
  for (int c = 0; c < 40; ++c) scene.lethal(m.cellOf({2.0, 0.0}).row, c) = true;  // 2 m ahead
  CriticContext c = scene.context();
  VelocityStage stage{VelocityParams{}};
  // Slow: the horizon (1.5 s) ends before the wall, so the robot may go on.
  const VelocityCommand slow = stage.compute(RobotState{0, 0, 0, 0.3, 0}, c);
  ASSERT_EQ(slow.status, VelocityStatus::kOk);
  for (const auto& q : slow.trajectories[slow.sample].poses) {
    const Cell cell = m.cellOf(q.head<2>());
    EXPECT_FALSE(scene.lethal(cell.row, cell.col));
  }
  // Fast and close: every sample of the window reaches the wall within the horizon -> stop.
  const VelocityCommand fast = stage.compute(RobotState{1.2, 0, 0, 0.65, 0}, c);
  EXPECT_EQ(fast.status, VelocityStatus::kNoFeasibleSample);
  EXPECT_EQ(fast.v, 0.0);
  EXPECT_EQ(fast.omega, 0.0);
  EXPECT_FALSE(fast.message.empty());
}

TEST(VelocityStage, BadInputStopsWithAStatus) {
  Scene scene;
  CriticContext c = scene.context();
  VelocityStage stage{VelocityParams{}};
  const VelocityCommand nan = stage.compute(RobotState{std::nan(""), 0, 0, 0, 0}, c);
  EXPECT_EQ(nan.status, VelocityStatus::kInvalidInput);
  EXPECT_EQ(nan.v, 0.0);
  EXPECT_EQ(stage.compute(RobotState{50, 0, 0, 0, 0}, c).status, VelocityStatus::kInvalidInput);
  c.waypoint = {std::nan(""), 0.0};
  EXPECT_EQ(stage.compute(RobotState{}, c).status, VelocityStatus::kInvalidInput);
  CriticContext empty;
  EXPECT_EQ(stage.compute(RobotState{}, empty).status, VelocityStatus::kInvalidInput);
  VelocityParams bad;
  bad.min_v = 1.0;
  EXPECT_THROW(VelocityStage{bad}, ParameterError);
  VelocityParams short_prediction;
  short_prediction.sim_dt = 0.5;
  short_prediction.prediction_time = 0.3;  // no rollout step to predict at
  EXPECT_THROW(VelocityStage{short_prediction}, ParameterError);
  EXPECT_STREQ(toString(VelocityStatus::kNoFeasibleSample), "no_feasible_sample");
}

/// A policy that throws on every second call, and one that picks an infeasible row.
class FlakyPolicy : public VelocityPolicy {
 public:
  int choose(const DwaRlObservation& o) override {
    if (++calls_ % 2 == 0) throw std::runtime_error("flaky: out of memory");
    return executedRow(o.feasible, -1);
  }
  std::string description() const override { return "flaky"; }

 private:
  int calls_ = 0;
};

class WrongRowPolicy : public VelocityPolicy {
 public:
  int choose(const DwaRlObservation& o) override {
    const auto infeasible = std::find(o.feasible.begin(), o.feasible.end(), char{0});
    return static_cast<int>(infeasible - o.feasible.begin());
  }
  std::string description() const override { return "wrong row"; }
};

TEST(VelocityStage, APolicyThatFailsGivesTheClassicChoiceWithAStatusNotAnException) {
  Scene scene;
  for (int r = 0; r < 40; ++r) scene.lethal(r, 14) = true;  // a wall: some samples infeasible
  const CriticContext c = scene.context();
  const RobotState state{0, 0, 0, 0.3, 0.0};
  VelocityStage classic(VelocityParams{});
  const VelocityCommand reference = classic.compute(state, c);
  ASSERT_EQ(reference.status, VelocityStatus::kOk);

  VelocityStage flaky(VelocityParams{}, std::make_unique<FlakyPolicy>());
  const VelocityCommand first = flaky.compute(state, c);
  EXPECT_EQ(first.status, VelocityStatus::kOk);
  VelocityCommand second;
  EXPECT_NO_THROW(second = flaky.compute(state, c));
  EXPECT_EQ(second.status, VelocityStatus::kPolicyFallback);
  EXPECT_NE(second.message.find("flaky: out of memory"), std::string::npos) << second.message;
  EXPECT_EQ(second.sample, reference.sample);
  EXPECT_EQ(second.v, reference.v);
  EXPECT_EQ(second.omega, reference.omega);
  EXPECT_TRUE(drives(second.status));

  VelocityStage wrong(VelocityParams{}, std::make_unique<WrongRowPolicy>());
  const VelocityCommand replaced = wrong.compute(state, c);
  EXPECT_EQ(replaced.status, VelocityStatus::kPolicyFallback);
  EXPECT_EQ(replaced.sample, reference.sample);
  EXPECT_NE(replaced.message.find("infeasible row"), std::string::npos);
  EXPECT_STREQ(toString(VelocityStatus::kPolicyFallback), "policy_fallback");
  EXPECT_FALSE(drives(VelocityStatus::kNoFeasibleSample));
}

TEST(TorchScriptPolicy, AModuleThatThrowsAtRunTimeFallsBackToTheClassicChoice) {
  if (!terp_common::torchScriptSupported()) GTEST_SKIP() << "built without libtorch";
  // The fixture raises when the first observation value exceeds 0.5, else returns logits.
  auto policy = loadTorchScriptPolicy(fixture("throwing_policy.pt"), 144, 10);
  DwaRlObservation o;
  o.samples = 144;
  o.frames = 10;
  o.data.assign(144u * 10 * kObservationFeatures, 0.0f);
  o.feasible.assign(144, 1);
  EXPECT_NO_THROW(policy->choose(o));
  o.data[0] = 0.9f;
  EXPECT_THROW(policy->choose(o), std::exception);

  Scene scene;
  VelocityStage stage(VelocityParams{}, std::move(policy));
  // Driving at 0.6 m/s the best row's speed (its first feature) is above 0.5: the module throws.
  const CriticContext c = scene.context();
  const RobotState fast{0, 0, 0, 0.6, 0.0};
  VelocityCommand cmd;
  ASSERT_NO_THROW(cmd = stage.compute(fast, c));
  ASSERT_GT(cmd.observation.data[0], 0.5f) << "the scene must make the fixture throw";
  EXPECT_EQ(cmd.status, VelocityStatus::kPolicyFallback) << cmd.message;
  EXPECT_NE(cmd.message.find("the policy failed"), std::string::npos) << cmd.message;
  EXPECT_EQ(cmd.sample, VelocityStage(VelocityParams{}).compute(fast, c).sample);
  // At 0.3 m/s it answers, and the stage follows it.
  EXPECT_EQ(stage.compute(RobotState{0, 0, 0, 0.3, 0.0}, c).status, VelocityStatus::kOk);
}

/// Loads `stem`.pt; its choices follow the golden logits of the Python export, among the
/// feasible rows.
void expectPolicyObeysGoldenLogits(const std::string& stem) {
  auto policy = loadTorchScriptPolicy(stem + ".pt", 144, 10);
  DwaRlObservation o;
  o.samples = 144;
  o.frames = 10;
  o.data = readValues(stem + ".golden_input.txt");
  ASSERT_EQ(o.data.size(), 144u * 10 * kObservationFeatures);
  const std::vector<float> logits = readValues(stem + ".golden_output.txt");
  ASSERT_EQ(logits.size(), 144u);
  std::vector<int> ranked(144);
  std::iota(ranked.begin(), ranked.end(), 0);
  std::sort(ranked.begin(), ranked.end(), [&](int a, int b) { return logits[a] > logits[b]; });
  // The choices below are the golden ranking's on any CPU only while the logits they compare
  // lie further apart than two outputs may differ (the export's derived tolerance, twice).
  const float atol = terp_test::goldenAtol(stem);
  ASSERT_GT(logits[ranked[0]] - logits[ranked[1]], 2.f * atol) << stem << ": a near tie";
  ASSERT_GT(logits[ranked[1]] - logits[ranked[2]], 2.f * atol) << stem << ": a near tie";
  o.feasible.assign(144, 1);
  EXPECT_EQ(policy->choose(o), ranked[0]);
  o.feasible[ranked[0]] = 0;  // masked: the next best feasible row
  EXPECT_EQ(policy->choose(o), ranked[1]);
  o.feasible.assign(144, 0);
  o.feasible[ranked[100]] = 1;
  EXPECT_EQ(policy->choose(o), ranked[100]);
}

TEST(TorchScriptPolicy, FixtureIsObeyedAmongFeasibleRows) {
  if (!terp_common::torchScriptSupported()) GTEST_SKIP() << "built without libtorch";
  expectPolicyObeysGoldenLogits(fixture("policy_fixture"));
}

TEST(TorchScriptPolicy, ShippedPolicyIsObeyedAmongFeasibleRows) {
  if (!terp_common::torchScriptSupported()) GTEST_SKIP() << "built without libtorch";
  expectPolicyObeysGoldenLogits(std::string(TERP_MODELS_DIR) + "/dwa_rl_policy");
}

TEST(TorchScriptPolicy, BadFilesFailAtLoadNamingTheFile) {
  if (!terp_common::torchScriptSupported()) GTEST_SKIP() << "built without libtorch";
  try {
    loadTorchScriptPolicy("/nonexistent/policy.pt", 144, 10);
    FAIL() << "no error";
  } catch (const ModelLoadError& e) {
    EXPECT_NE(std::string(e.what()).find("'/nonexistent/policy.pt' does not exist"),
              std::string::npos);
    EXPECT_NE(std::string(e.what()).find("(1, 144, 10, 5)"), std::string::npos);
  }
  // The attention fixture is TorchScript but has the wrong contract for a policy.
  EXPECT_THROW(loadTorchScriptPolicy(fixture("attention_fixture.pt"), 144, 10), ModelLoadError);
}

}  // namespace
}  // namespace terp_local_planner
