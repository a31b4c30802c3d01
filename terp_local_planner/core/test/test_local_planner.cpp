#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "terp_local_planner/local_planner.h"

namespace terp_local_planner {
namespace {

// A world-aligned 80 x 80 map of 0.5 m cells over x in [-10, 30), y in [-20, 20), with a lethal
// disc of 3 m radius on the straight line from the start (0, 0) to the goal (20, 0).
struct World {
  Grid cost = Grid::Constant(80, 80, 10.f);
  MaskGrid lethal = MaskGrid::Constant(80, 80, false);
  CellMapping mapping = CellMapping::worldAligned(-10.0, -20.0, 0.5);
  World() {
    for (int r = 0; r < 80; ++r) {
      for (int c = 0; c < 80; ++c) {
        const Eigen::Vector2d p = mapping.centreOf({r, c});
        const double d = (p - Eigen::Vector2d(10.0, 0.3)).norm();
        if (d < 3.0) lethal(r, c) = true;
        if (d < 5.0) cost(r, c) = 60.f;
      }
    }
  }
  CostMapView view() const { return {&cost, &lethal, mapping}; }
};

// Closed loop: command, then one control period (0.1 s) of the unicycle, for `steps` periods.
struct Drive {
  RobotState state;
  int replans = 0;
  PlannerOutput last;
  bool entered_lethal = false;
};

Drive drive(LocalPlanner& planner, const World& world, int steps) {
  Drive d;
  VelocityParams one_period;
  one_period.sim_time = one_period.sim_dt = 0.1;
  for (int step = 0; step < steps; ++step) {
    d.last = planner.computeVelocity(world.view(), 1, d.state);
    if (d.last.status != PlannerStatus::kMoving) break;
    d.replans += d.last.replanned;
    const Trajectory t = rollout(d.state, d.last.v, d.last.omega, one_period);
    d.state = {t.poses.back().x(), t.poses.back().y(), t.poses.back().z(), d.last.v, d.last.omega};
    const Cell cell = world.mapping.cellOf({d.state.x, d.state.y});
    d.entered_lethal |= world.lethal(cell.row, cell.col);
  }
  return d;
}

TEST(CommandWithinLimits, ClampsToTheLimitsExactlyAndZeroesNonFinitePairs) {
  PlannerParams p;  // max_v 0.65, max_omega 0.4, min_v 0, backoff_speed 0.2
  // A dynamic-window sample one ulp over the limit (seen in a benchmark episode): the robot
  // gets the limit itself, as the ROS adapters have always sent it.
  const auto [v, omega] = commandWithinLimits(0.3, 0.4000000000000001, p);
  EXPECT_EQ(v, 0.3);
  EXPECT_EQ(omega, 0.4);
  EXPECT_EQ(commandWithinLimits(1.0, -1.0, p), std::make_pair(0.65, -0.4));
  EXPECT_EQ(commandWithinLimits(-0.2, 0.0, p).first, -0.2) << "the back-off reverses";
  EXPECT_EQ(commandWithinLimits(-1.0, 0.0, p).first, -0.2) << "no faster";
  EXPECT_EQ(commandWithinLimits(std::nan(""), 0.1, p), std::make_pair(0.0, 0.0));
  EXPECT_EQ(commandWithinLimits(0.1, INFINITY, p), std::make_pair(0.0, 0.0));
}

TEST(LocalPlanner, DrivesAroundALethalDiscToAGoalInsideTheMap) {
  World world;
  LocalPlanner planner{PlannerParams{}};
  planner.setGoal({20.0, 0.0});
  const Drive d = drive(planner, world, 1500);
  EXPECT_EQ(d.last.status, PlannerStatus::kGoalReached) << d.last.message;
  EXPECT_TRUE(planner.goalReached(d.state));
  EXPECT_FALSE(d.entered_lethal);
  EXPECT_EQ(d.last.waypoint.status, WaypointStatus::kGoal) << "planned to the goal directly";
}

TEST(LocalPlanner, ACyclesWorkCountsItsSearchItsRolloutsAndItsObstacleComparisons) {
  World world;
  LocalPlanner planner{PlannerParams{}};
  planner.setGoal({20.0, 0.0});
  const PlannerOutput first = planner.computeVelocity(world.view(), 1, RobotState{});
  ASSERT_EQ(first.status, PlannerStatus::kMoving) << first.message;
  ASSERT_TRUE(first.replanned);
  std::size_t poses = 0;
  for (const Trajectory& t : first.velocity.trajectories) poses += t.poses.size();
  EXPECT_EQ(first.velocity.rollout_poses, poses);  // no obstacle: no prediction rollouts
  EXPECT_EQ(first.velocity.pose_point_pairs, 0u);
  EXPECT_EQ(first.cells_settled, first.waypoint.cells_settled);
  EXPECT_GT(first.cells_settled, 0u);
  EXPECT_EQ(first.work(), first.cells_settled + poses);
  // The same map again: the plan is kept, no search; an obstacle ahead moving across (0.5 m/s,
  // frames newest first) adds the prediction's comparisons.
  std::vector<std::vector<Eigen::Vector2d>> frames;
  for (int k = 0; k < 10; ++k) frames.push_back({{4.0, 0.5 - 0.05 * k}, {4.0, 0.7 - 0.05 * k}});
  const PlannerOutput second = planner.computeVelocity(world.view(), 1, RobotState{}, frames);
  ASSERT_FALSE(second.replanned);
  EXPECT_EQ(second.cells_settled, 0u);
  EXPECT_GT(second.velocity.pose_point_pairs, 0u);
  EXPECT_GT(second.velocity.rollout_poses, poses);  // the prediction's rollouts too
  EXPECT_EQ(second.work(), second.velocity.rollout_poses + second.velocity.pose_point_pairs);
  // Standing still, it is where the frames say: only their clearance judges it, no prediction.
  const std::vector<std::vector<Eigen::Vector2d>> still(10, {{4.0, 0.5}, {4.0, 0.7}});
  const PlannerOutput third = planner.computeVelocity(world.view(), 1, RobotState{}, still);
  EXPECT_EQ(third.velocity.pose_point_pairs, 0u);
  EXPECT_EQ(third.velocity.rollout_poses, poses);
}

TEST(LocalPlanner, ACrowdOfMovingPointsCostsNoMoreThanTheDiscCapAllows) {
  // A ring of 30 single points 2.5 m around the standing robot (separate obstacles, 0.52 m
  // apart), all walking outwards at 0.5 m/s: every disc's lower bound lies below every
  // clearance, so the prediction's search compares each rollout with all of them. With the cap
  // it compares each rollout with at most max_predicted_discs discs, one box test each besides
  // (the window's rollouts and yielding's alike).
  std::vector<std::vector<Eigen::Vector2d>> frames;
  for (int k = 0; k < 10; ++k) {  // newest first, 0.1 s apart
    std::vector<Eigen::Vector2d> frame;
    for (int i = 0; i < 30; ++i) {
      const double a = 2 * M_PI * i / 30.0;
      frame.push_back((2.5 - 0.05 * k) * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    frames.push_back(frame);
  }
  World world;
  const auto pairs = [&](int cap) {
    PlannerParams params;
    params.velocity.max_predicted_discs = cap;
    LocalPlanner planner{params};
    planner.setGoal({20.0, 0.0});
    const PlannerOutput out = planner.computeVelocity(world.view(), 1, RobotState{}, frames);
    const VelocityParams& vp = params.velocity;
    // The window's rollouts, and yielding's: standing and at most 10 ways out.
    const std::size_t rollouts = out.velocity.trajectories.size() + 11;
    const std::size_t poses = static_cast<std::size_t>(rolloutSteps(vp.prediction_time, vp.sim_dt));
    return std::make_pair(out.velocity.pose_point_pairs, rollouts * (poses + 1));
  };
  const auto [capped, per_disc] = pairs(16);
  EXPECT_GT(capped, 0u);
  EXPECT_LE(capped, 16 * per_disc);
  const std::size_t all = pairs(0).first;
  EXPECT_GT(all, 16 * per_disc) << "without the cap the crowd costs more than the cap allows";
}

TEST(LocalPlanner, AGoalInALethalCellIsApproachedAndTheRobotStopsAtTheNearestReachableCell) {
  World world;  // the goal (10, 0.3) is the lethal disc's centre, 3 m inside it
  LocalPlanner planner{PlannerParams{}};
  planner.setGoal({10.0, 0.3});
  const Drive d = drive(planner, world, 1500);
  EXPECT_FALSE(d.entered_lethal);
  EXPECT_EQ(d.last.status, PlannerStatus::kNoSafeWaypoint) << d.last.message;
  EXPECT_NE(d.last.message.find("the goal lies in a lethal cell"), std::string::npos)
      << d.last.message;
  EXPECT_EQ(d.last.waypoint.status, WaypointStatus::kNearestToGoal);
  const double from_goal =
      (Eigen::Vector2d(d.state.x, d.state.y) - Eigen::Vector2d(10, 0.3)).norm();
  // At the edge the inflation leaves open (3 m disc + inflation), not circling it.
  EXPECT_GT(from_goal, 3.0);
  EXPECT_LT(from_goal, 3.0 + PlannerParams{}.waypoint.inflation_radius + 1.0) << from_goal;
  // It stays stopped: standing there is not a lack of progress to back off from.
  RobotState still = d.state;
  still.v = still.omega = 0;
  for (int i = 0; i < 100; ++i) {
    const PlannerOutput out = planner.computeVelocity(world.view(), 1, still);
    ASSERT_EQ(out.status, PlannerStatus::kNoSafeWaypoint) << i << ": " << out.message;
  }
}

TEST(LocalPlanner, FollowsSuccessiveArcWaypointsTowardsAFarGoal) {
  World world;
  LocalPlanner planner{PlannerParams{}};
  planner.setGoal({200.0, 0.0});  // far outside the map
  const Drive d = drive(planner, world, 350);
  EXPECT_EQ(d.last.status, PlannerStatus::kMoving) << d.last.message;
  EXPECT_FALSE(d.entered_lethal);
  EXPECT_GT(d.replans, 3) << "re-planned on reaching each waypoint";
  EXPECT_GT(d.state.x, 13.0) << "past the lethal disc";
  EXPECT_EQ(d.last.waypoint.status, WaypointStatus::kArc);
}

TEST(LocalPlanner, StatusesWithoutGoalAtTheGoalAndForANewMap) {
  World world;
  LocalPlanner planner{PlannerParams{}};
  EXPECT_EQ(planner.computeVelocity(world.view(), 1, RobotState{}).status, PlannerStatus::kNoGoal);
  planner.setGoal({0.5, 0.0});
  const PlannerOutput at_goal = planner.computeVelocity(world.view(), 1, RobotState{});
  EXPECT_EQ(at_goal.status, PlannerStatus::kGoalReached);
  EXPECT_EQ(at_goal.v, 0.0);
  planner.setGoal({20.0, 0.0});
  EXPECT_TRUE(planner.computeVelocity(world.view(), 1, RobotState{}).replanned);
  EXPECT_FALSE(planner.computeVelocity(world.view(), 1, RobotState{}).replanned);
  EXPECT_FALSE(planner.computeVelocity(world.view(), 2, RobotState{}).replanned)
      << "a new map that leaves the path free keeps it";
  ASSERT_TRUE(planner.waypoint().has_value());
  ASSERT_FALSE(planner.path().empty());
  const Cell on_path = world.view().mapping.cellOf(planner.path()[planner.path().size() / 2]);
  world.lethal(on_path.row, on_path.col) = true;
  EXPECT_FALSE(planner.computeVelocity(world.view(), 2, RobotState{}).replanned)
      << "the same map version is not looked at again";
  EXPECT_TRUE(planner.computeVelocity(world.view(), 3, RobotState{}).replanned)
      << "a new map blocking the path re-plans";
  world.lethal(on_path.row, on_path.col) = false;
  RobotState nan;
  nan.x = std::nan("");
  EXPECT_EQ(planner.computeVelocity(world.view(), 2, nan).status, PlannerStatus::kInvalidInput);
  EXPECT_EQ(planner.computeVelocity(world.view(), 3, RobotState{60, 0, 0, 0, 0}).status,
            PlannerStatus::kInvalidInput);
  world.lethal.setConstant(true);
  const PlannerOutput blocked = planner.computeVelocity(world.view(), 4, RobotState{});
  EXPECT_EQ(blocked.status, PlannerStatus::kNoSafeWaypoint);
  EXPECT_EQ(blocked.v, 0.0);
  EXPECT_EQ(blocked.omega, 0.0);
}

// A policy that never goes: the feasible row of the lowest v (then the least |omega|), as a
// learner might when every way forward looks bad.
class StandingPolicy : public VelocityPolicy {
 public:
  int choose(const DwaRlObservation& o) override {
    int best = -1;
    for (int row = 0; row < o.samples; ++row) {
      if (!o.feasible[row]) continue;
      const auto value = [&](int r, int f) {
        return o.data[(r * o.frames) * kObservationFeatures + f];
      };
      if (best < 0 || value(row, 0) < value(best, 0) ||
          (value(row, 0) == value(best, 0) && std::abs(value(row, 1)) < std::abs(value(best, 1)))) {
        best = row;
      }
    }
    return best;
  }
  std::string description() const override { return "standing"; }
};

double distanceTo(const std::vector<Eigen::Vector2d>& path, const Eigen::Vector2d& p) {
  double d = 1e9;
  for (const auto& q : path) d = std::min(d, (q - p).norm());
  return d;
}

TEST(LocalPlanner, NoProgressForTheWindowBacksOffAndReplansRoundTheSpot) {
  World world;
  PlannerParams p;  // recovery after 5 s within 0.3 m; back off 1.2 m at 0.2 m/s
  LocalPlanner planner{p, std::make_unique<StandingPolicy>()};
  planner.setGoal({20.0, 0.0});
  VelocityParams one_period;
  one_period.sim_time = one_period.sim_dt = 0.1;
  RobotState state;
  std::vector<PlannerStatus> statuses;
  std::vector<Eigen::Vector2d> path_before, path_after;
  for (int step = 0; step < 130; ++step) {
    const PlannerOutput out = planner.computeVelocity(world.view(), 1, state);
    statuses.push_back(out.status);
    if (step == 10) path_before = planner.path();
    if (out.replanned && step > 50) path_after = planner.path();
    ASSERT_TRUE(drives(out.status)) << toString(out.status) << ": " << out.message;
    const Trajectory t = rollout(state, out.v, out.omega, one_period);
    state = {t.poses.back().x(), t.poses.back().y(), t.poses.back().z(), out.v, out.omega};
  }
  const auto first = std::find(statuses.begin(), statuses.end(), PlannerStatus::kRecovering);
  ASSERT_NE(first, statuses.end()) << "it recovered";
  EXPECT_EQ(first - statuses.begin(), 50) << "after 5 s (50 periods) without progress";
  const auto recovering = std::count(statuses.begin(), statuses.end(), PlannerStatus::kRecovering);
  EXPECT_EQ(recovering, 60) << "1.2 m at 0.2 m/s";
  EXPECT_NEAR(state.x, -1.2, 0.05) << "backed off straight back";
  ASSERT_EQ(planner.traps().size(), 1u);
  EXPECT_LT(planner.traps()[0].norm(), 0.05) << "the spot it made no progress at";
  ASSERT_FALSE(path_after.empty()) << "re-planned after the back-off";
  EXPECT_LT(distanceTo(path_before, {0.0, 0.0}), 0.4) << "the first path led over the spot";
  EXPECT_GT(distanceTo(path_after, {0.0, 0.0}), 0.7) << "the new one goes round it";
  planner.clearGoal();
  EXPECT_TRUE(planner.traps().empty());
}

TEST(LocalPlanner, AWindowWithNoFeasibleSampleEndsInTheRecoveryNotInStanding) {
  // A wall 1 m ahead, open only far to the left (so a waypoint exists), and a robot that may
  // not drive slower than 0.4 m/s: every sample of the window reaches the wall within 1.5 s.
  World world;
  for (int r = 0; r < 80; ++r) {
    for (int c = 0; c < 80; ++c) {
      const Eigen::Vector2d p = world.mapping.centreOf({r, c});
      if (p.x() > 1.0 && p.x() < 1.7 && std::abs(p.y() - 8.0) > 1.5) world.lethal(r, c) = true;
    }
  }
  PlannerParams p;
  p.velocity.min_v = 0.4;
  LocalPlanner planner{p};
  planner.setGoal({20.0, 0.0});
  std::vector<PlannerOutput> outs;
  for (int step = 0; step < 52; ++step) {
    outs.push_back(planner.computeVelocity(world.view(), 1, RobotState{}));  // it cannot move
  }
  for (int step = 0; step < 50; ++step) {
    ASSERT_EQ(outs[step].status, PlannerStatus::kNoFeasibleSample)
        << step << ": " << outs[step].message;
    EXPECT_EQ(outs[step].v, 0.0);
  }
  EXPECT_EQ(outs[50].status, PlannerStatus::kRecovering) << outs[50].message;
  EXPECT_DOUBLE_EQ(outs[50].v, -p.planner.backoff_speed) << "backs off the way it came";
  EXPECT_EQ(planner.traps().size(), 1u) << "and re-plans round the spot afterwards";
}

TEST(LocalPlanner, ABackOffThatIsNotFeasibleReplansAtOnceAndZeroProgressNeverRecovers) {
  World world;
  const Cell behind = world.mapping.cellOf({-0.5, 0.0});
  world.lethal(behind.row, behind.col) = true;  // right behind the robot's footprint
  LocalPlanner planner{PlannerParams{}, std::make_unique<StandingPolicy>()};
  planner.setGoal({20.0, 0.0});
  int replans_after_window = 0;
  for (int step = 0; step < 60; ++step) {
    const PlannerOutput out = planner.computeVelocity(world.view(), 1, RobotState{});
    EXPECT_NE(out.status, PlannerStatus::kRecovering) << "nowhere to back off to";
    if (step >= 50) replans_after_window += out.replanned;
  }
  EXPECT_EQ(planner.traps().size(), 1u);
  EXPECT_EQ(replans_after_window, 1) << "re-planned round the spot once";
  PlannerParams never;
  never.planner.recovery_progress = 0.0;
  LocalPlanner patient{never, std::make_unique<StandingPolicy>()};
  patient.setGoal({20.0, 0.0});
  for (int step = 0; step < 200; ++step) {
    EXPECT_EQ(patient.computeVelocity(world.view(), 1, RobotState{}).status,
              PlannerStatus::kMoving);
  }
  EXPECT_TRUE(patient.traps().empty());
}

// Ten laser frames (newest first, 0.1 s apart) of a 0.2 m wide obstacle at x = 0.3 m crossing
// the robot's line from the left at `speed` [m/s]; its nearest point is 0.5 m from the robot now.
std::vector<std::vector<Eigen::Vector2d>> crossingFrames(double speed) {
  std::vector<std::vector<Eigen::Vector2d>> frames;
  for (int age = 0; age < 10; ++age) {
    const double y = 0.5 + speed * 0.1 * age;
    frames.push_back({{0.3, y - 0.1}, {0.3, y}, {0.3, y + 0.1}});
  }
  return frames;
}

TEST(LocalPlanner, YieldsToAnObstacleThatWouldWalkIntoTheStandingRobot) {
  World world;
  LocalPlanner planner{PlannerParams{}};
  planner.setGoal({20.0, 0.0});
  const PlannerOutput out =
      planner.computeVelocity(world.view(), 1, RobotState{}, crossingFrames(0.4));
  EXPECT_EQ(out.velocity.status, VelocityStatus::kNoFeasibleSample) << "within the robot radius";
  ASSERT_EQ(out.status, PlannerStatus::kRecovering) << out.message;
  EXPECT_NE(out.message.find("yielding"), std::string::npos) << out.message;
  EXPECT_DOUBLE_EQ(out.v, -PlannerParams{}.planner.backoff_speed);
  // The arc chosen keeps the robot clearer of the crossing obstacle than standing does.
  const VelocityParams& vp = planner.params().velocity;
  VelocityParams ahead = vp;
  ahead.sim_time = vp.prediction_time;
  const MovingPoints moving =
      trackObstacles(makeObstacleFrames(crossingFrames(0.4), Eigen::Vector2d::Zero()), vp);
  ASSERT_FALSE(moving.points.empty());
  EXPECT_NEAR(moving.velocities[0].y(), -0.4, 1e-9);
  const double standing = predictedClearance(rollout({}, 0.0, 0.0, ahead), vp.sim_dt, moving);
  const double backing =
      predictedClearance(rollout({}, out.v, out.omega, ahead), vp.sim_dt, moving);
  EXPECT_LT(standing, vp.robot_radius) << "standing, it would be hit";
  EXPECT_GT(backing, standing);
}

// Frames (newest first, 0.1 s apart) of a 0.2 m obstacle now at `at`, walking at `velocity`.
std::vector<std::vector<Eigen::Vector2d>> walkingFrames(const Eigen::Vector2d& at,
                                                        const Eigen::Vector2d& velocity) {
  std::vector<std::vector<Eigen::Vector2d>> frames;
  for (int age = 0; age < 10; ++age) {
    const Eigen::Vector2d c = at - 0.1 * age * velocity;
    frames.push_back({c + Eigen::Vector2d(0, -0.1), c, c + Eigen::Vector2d(0, 0.1)});
  }
  return frames;
}

// The predicted clearance [m] of the obstacle in `frames` to the robot at the origin driving
// (v, omega), over the prediction's horizon.
double predictedFromOrigin(const LocalPlanner& planner,
                           const std::vector<std::vector<Eigen::Vector2d>>& frames, double v,
                           double omega) {
  const VelocityParams& vp = planner.params().velocity;
  VelocityParams ahead = vp;
  ahead.sim_time = vp.prediction_time;
  const MovingPoints moving =
      trackObstacles(makeObstacleFrames(frames, Eigen::Vector2d::Zero()), vp);
  return predictedClearance(rollout({}, v, omega, ahead), vp.sim_dt, moving);
}

TEST(LocalPlanner, GetsOutOfTheWayOfAnObstacleFromTheFrontTheSideAndBehind) {
  struct Case {
    const char* from;
    Eigen::Vector2d at, velocity;
    bool forwards;  // the way out: forwards (else backwards)
  };
  const std::vector<Case> cases = {
      {"the front", {0.5, 0.0}, {-0.4, 0.0}, false},
      {"the side", {0.3, 0.5}, {0.0, -0.4}, false},
      {"behind", {-0.5, 0.0}, {0.4, 0.0}, true},
  };
  World world;
  for (const Case& c : cases) {
    LocalPlanner planner{PlannerParams{}};
    planner.setGoal({20.0, 0.0});
    const auto frames = walkingFrames(c.at, c.velocity);
    const PlannerOutput out = planner.computeVelocity(world.view(), 1, RobotState{}, frames);
    EXPECT_EQ(out.velocity.status, VelocityStatus::kNoFeasibleSample) << c.from;
    ASSERT_EQ(out.status, PlannerStatus::kRecovering) << c.from << ": " << out.message;
    EXPECT_NE(out.message.find("out of its way"), std::string::npos) << out.message;
    EXPECT_EQ(out.v > 0, c.forwards) << c.from << ": v " << out.v;
    const double standing = predictedFromOrigin(planner, frames, 0.0, 0.0);
    EXPECT_LT(standing, planner.params().planner.yield_clearance) << c.from;
    EXPECT_GT(predictedFromOrigin(planner, frames, out.v, out.omega), standing) << c.from;
  }
}

TEST(LocalPlanner, TurningInPlaceInAnObstaclesWayIsStandingInIt) {
  // The goal lies behind the robot: the window turns it in place. A cylinder walks at it from
  // the left, 1.3 m away, too far for the window to rule anything out yet.
  World world;
  const auto frames = walkingFrames({0.0, 1.3}, {0.0, -0.4});
  LocalPlanner alone{PlannerParams{}};
  alone.setGoal({-20.0, 0.5});
  const PlannerOutput turning = alone.computeVelocity(world.view(), 1, RobotState{});
  ASSERT_EQ(turning.status, PlannerStatus::kMoving) << turning.message;
  ASSERT_LT(std::abs(turning.v), PlannerParams{}.planner.yield_speed) << "the test needs a turn";
  LocalPlanner planner{PlannerParams{}};
  planner.setGoal({-20.0, 0.5});
  const PlannerOutput out = planner.computeVelocity(world.view(), 1, RobotState{}, frames);
  EXPECT_NE(out.velocity.status, VelocityStatus::kNoFeasibleSample) << "the window had a way";
  ASSERT_EQ(out.status, PlannerStatus::kRecovering) << out.message;
  EXPECT_NE(out.message.find("out of its way"), std::string::npos) << out.message;
  EXPECT_GE(std::abs(out.v), PlannerParams{}.planner.backoff_speed);
  EXPECT_GT(predictedFromOrigin(planner, frames, out.v, out.omega),
            predictedFromOrigin(planner, frames, 0.0, 0.0));
  // With yield_speed 0 it turns as before, into the cylinder's path.
  PlannerParams only_cornered;
  only_cornered.planner.yield_speed = 0.0;
  LocalPlanner old{only_cornered};
  old.setGoal({-20.0, 0.5});
  const PlannerOutput before = old.computeVelocity(world.view(), 1, RobotState{}, frames);
  EXPECT_EQ(before.status, PlannerStatus::kMoving) << before.message;
  EXPECT_LT(std::abs(before.v), PlannerParams{}.planner.yield_speed);
}

TEST(LocalPlanner, KeepsTheWayOutItTookWhileThatStillBeatsStanding) {
  // Alone, an obstacle crossing just behind the robot makes it drive out forwards. Having just
  // backed out of the way of one from the front, it keeps backing (turning) while that keeps it
  // clearer than standing: switching each period, it went nowhere.
  World world;
  const auto behind = walkingFrames({-0.1, 0.6}, {0.0, -0.4});
  LocalPlanner fresh{PlannerParams{}};
  fresh.setGoal({20.0, 0.0});
  const PlannerOutput alone = fresh.computeVelocity(world.view(), 1, RobotState{}, behind);
  ASSERT_EQ(alone.status, PlannerStatus::kRecovering) << alone.message;
  ASSERT_GT(alone.v, 0.0) << alone.message;
  LocalPlanner backing{PlannerParams{}};
  backing.setGoal({20.0, 0.0});
  const PlannerOutput first = backing.computeVelocity(world.view(), 1, RobotState{},
                                                      walkingFrames({0.5, 0.0}, {-0.4, 0.0}));
  ASSERT_LT(first.v, 0.0) << first.message;
  const PlannerOutput next = backing.computeVelocity(world.view(), 1, RobotState{}, behind);
  ASSERT_EQ(next.status, PlannerStatus::kRecovering) << next.message;
  EXPECT_LT(next.v, 0.0) << next.message;
  EXPECT_GT(predictedFromOrigin(backing, behind, next.v, next.omega),
            predictedFromOrigin(backing, behind, 0.0, 0.0));
}

TEST(LocalPlanner, NeverReversesOntoGroundItHasNotSeen) {
  // The obstacle from the front, the ground behind the robot never observed: it does not back
  // into it (it turns out of the way forwards, or stops).
  World world;
  MaskGrid observed = MaskGrid::Constant(80, 80, true);
  for (int r = 0; r < 80; ++r) {
    for (int c = 0; c < 80; ++c) observed(r, c) = world.mapping.centreOf({r, c}).x() > -0.25;
  }
  CostMapView view = world.view();
  view.observed = &observed;
  LocalPlanner planner{PlannerParams{}};
  planner.setGoal({20.0, 0.0});
  const PlannerOutput out =
      planner.computeVelocity(view, 1, RobotState{}, walkingFrames({0.5, 0.0}, {-0.4, 0.0}));
  EXPECT_GE(out.v, 0.0) << out.message;
  // Seen, the same ground is where it backs out.
  LocalPlanner seen{PlannerParams{}};
  seen.setGoal({20.0, 0.0});
  EXPECT_LT(
      seen.computeVelocity(world.view(), 1, RobotState{}, walkingFrames({0.5, 0.0}, {-0.4, 0.0})).v,
      0.0);
}

TEST(LocalPlanner, WithNoWayOutItStopsAndSaysSo) {
  // Lethal ground right behind and just ahead, across the map; the obstacle from the side.
  World world;
  for (const double x : {-0.5, 0.9}) {
    for (int r = 0; r < 80; ++r) world.lethal(r, world.mapping.cellOf({x, 0.0}).col) = true;
  }
  LocalPlanner planner{PlannerParams{}};
  planner.setGoal({20.0, 0.0});
  const PlannerOutput out =
      planner.computeVelocity(world.view(), 1, RobotState{}, walkingFrames({0.3, 0.5}, {0, -0.4}));
  EXPECT_EQ(out.status, PlannerStatus::kNoSafeWaypoint) << out.message;  // the lethal ahead
  EXPECT_EQ(out.v, 0.0);
  EXPECT_EQ(out.omega, 0.0);
  EXPECT_NE(out.message.find("no way out"), std::string::npos) << out.message;
  EXPECT_GT(out.velocity.pose_point_pairs, 0u) << "the ways out it judged count as work";
}

TEST(LocalPlanner, StandsWhereTheObstaclesPathMissesTheRobot) {
  // Walking across 1.5 m ahead, it never comes within yield_clearance of the standing robot:
  // nothing is feasible (the goal lies behind the lethal column just ahead), and it stands.
  World world;
  for (int r = 0; r < 80; ++r) world.lethal(r, world.mapping.cellOf({0.7, 0.0}).col) = true;
  LocalPlanner planner{PlannerParams{}};
  planner.setGoal({20.0, 0.0});
  const auto frames = walkingFrames({2.2, 1.0}, {0.0, -0.4});
  ASSERT_GE(predictedFromOrigin(planner, frames, 0.0, 0.0),
            planner.params().planner.yield_clearance);
  const PlannerOutput out = planner.computeVelocity(world.view(), 1, RobotState{}, frames);
  EXPECT_NE(out.status, PlannerStatus::kRecovering) << out.message;
  EXPECT_EQ(out.v, 0.0) << out.message;
}

TEST(LocalPlanner, YieldsWhenTheObstacleAlsoClosesEveryWayOutInTheCostMap) {
  World world;
  for (int r = 0; r < 80; ++r) {  // a lethal ring 2 m round the robot: no arc cell is reachable
    for (int c = 0; c < 80; ++c) {
      const double d = world.mapping.centreOf({r, c}).norm();
      if (d > 1.8 && d < 2.6) world.lethal(r, c) = true;
    }
  }
  LocalPlanner planner{PlannerParams{}};
  planner.setGoal({20.0, 0.0});
  const PlannerOutput alone = planner.computeVelocity(world.view(), 1, RobotState{});
  ASSERT_EQ(alone.status, PlannerStatus::kNoSafeWaypoint) << alone.message;
  const PlannerOutput out =
      planner.computeVelocity(world.view(), 2, RobotState{}, crossingFrames(0.4));
  EXPECT_EQ(out.status, PlannerStatus::kRecovering) << out.message;
  EXPECT_LT(out.v, 0.0);
}

TEST(LocalPlanner, DoesNotYieldWhenSwitchedOffOrWhenTheTerrainBehindIsLethal) {
  World world;
  PlannerParams off;
  off.planner.yield_clearance = 0.0;
  LocalPlanner patient{off};
  patient.setGoal({20.0, 0.0});
  const PlannerOutput stands =
      patient.computeVelocity(world.view(), 1, RobotState{}, crossingFrames(0.4));
  EXPECT_EQ(stands.status, PlannerStatus::kNoFeasibleSample) << stands.message;
  EXPECT_EQ(stands.v, 0.0);
  for (int r = 0; r < 80; ++r) {  // lethal ground right behind the robot, across the map
    const Cell c = world.mapping.cellOf({-0.5, 0.0});
    world.lethal(r, c.col) = true;
  }
  LocalPlanner cornered{PlannerParams{}};
  cornered.setGoal({20.0, 0.0});
  const PlannerOutput out =
      cornered.computeVelocity(world.view(), 1, RobotState{}, crossingFrames(0.4));
  EXPECT_EQ(out.status, PlannerStatus::kNoFeasibleSample) << out.message;
}

TEST(PlanLocalGoal, IsTheFirstPlanPointBeyondTheMapAfterTheRobotOrTheFinalGoal) {
  const Eigen::AlignedBox2d map(Eigen::Vector2d(-5, -5), Eigen::Vector2d(5, 5));
  std::vector<Eigen::Vector2d> plan;
  for (int i = -3; i <= 12; ++i) plan.emplace_back(i, 0.5 * i);  // leaves at x = 6
  const auto g = planLocalGoal(plan, {0.2, 0.0}, map);
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(*g, Eigen::Vector2d(6, 3));
  // A plan that comes back into the map after leaving it: the first exit counts.
  plan = {{0, 0}, {3, 0}, {7, 0}, {3, 3}, {1, 1}};
  EXPECT_EQ(*planLocalGoal(plan, {0, 0}, map), Eigen::Vector2d(7, 0));
  // The earlier part of the plan (behind the robot) does not count.
  plan = {{-9, 0}, {-4, 0}, {0, 0}, {2, 1}};
  EXPECT_EQ(*planLocalGoal(plan, {0, 0}, map), Eigen::Vector2d(2, 1)) << "never leaves: the end";
  // The nearest plan point already outside: that point (the direction to head for).
  EXPECT_EQ(*planLocalGoal({{8, 0}, {9, 0}}, {0, 0}, map), Eigen::Vector2d(8, 0));
  EXPECT_FALSE(planLocalGoal({}, {0, 0}, map).has_value());
}

TEST(PlanLocalGoal, ALookaheadTakesThePointThatFarAlongThePlanBeforeTheMapsEdge) {
  const Eigen::AlignedBox2d map(Eigen::Vector2d(-5, -5), Eigen::Vector2d(5, 5));
  // Round a hazard inside the map: 2 m back, 3 m up, then on to x = 9 beyond the map.
  const std::vector<Eigen::Vector2d> plan = {{0, 0},  {-1, 0}, {-2, 0}, {-2, 1}, {-2, 2},
                                             {-2, 3}, {0, 3},  {3, 3},  {6, 3},  {9, 3}};
  EXPECT_EQ(*planLocalGoal(plan, {0, 0}, map), Eigen::Vector2d(6, 3)) << "0: the map's edge";
  // 4 m along the plan from its nearest point: (-2, 2), though (6, 3) is nearer the goal's way.
  EXPECT_EQ(*planLocalGoal(plan, {0.1, 0}, map, 4.0), Eigen::Vector2d(-2, 2));
  // Measured from the nearest point on, not from the plan's start.
  EXPECT_EQ(*planLocalGoal(plan, {-2.1, 1.1}, map, 4.0), Eigen::Vector2d(0, 3));
  // The map's edge comes first: the edge.
  EXPECT_EQ(*planLocalGoal(plan, {0, 0}, map, 50.0), Eigen::Vector2d(6, 3));
  // A plan shorter than the lookahead, inside the map: its end.
  EXPECT_EQ(*planLocalGoal({{0, 0}, {1, 0}}, {0, 0}, map, 4.0), Eigen::Vector2d(1, 0));
}

TEST(PlanLocalGoal, WithALookaheadTheRobotKeepsToAPlanThatBendsInsideTheWindow) {
  // Open ground; the plan (a route that knows what the window does not, e.g. a dead end ahead)
  // goes 8 m up first, then across and out of the map at x = 30. With the goal at the map's edge
  // (lookahead 0) the robot heads straight for the exit; with a lookahead it drives up the plan.
  const Grid cost = Grid::Constant(80, 80, 10.f);
  const MaskGrid lethal = MaskGrid::Constant(80, 80, false);
  const CostMapView map{&cost, &lethal, CellMapping::worldAligned(-10.0, -20.0, 0.5)};
  std::vector<Eigen::Vector2d> plan;
  for (int i = 0; i <= 16; ++i) plan.emplace_back(0.0, 0.5 * i);  // up to y = 8
  for (int i = 1; i <= 60; ++i) plan.emplace_back(0.5 * i, 8.0);  // then across to x = 30
  const auto drive = [&](double lookahead) {
    PlannerParams p;
    p.route.plan_lookahead = lookahead;
    LocalPlanner planner{p};
    planner.setPlan(plan);
    VelocityParams one_period;
    one_period.sim_time = one_period.sim_dt = 0.1;
    RobotState state{0.0, 0.0, M_PI / 2, 0.0, 0.0};  // facing up the plan
    for (int step = 0; step < 100; ++step) {         // 10 s
      const PlannerOutput out = planner.computeVelocity(map, 1, state);
      EXPECT_EQ(out.status, PlannerStatus::kMoving) << out.message << " at step " << step;
      // The point 4 m along lies inside the map: it gives the arc its direction (Eq. 13-15).
      EXPECT_TRUE(out.waypoint.status == WaypointStatus::kArc ||
                  out.waypoint.status == WaypointStatus::kWidenedArc)
          << toString(out.waypoint.status) << " at step " << step;
      const Trajectory t = rollout(state, out.v, out.omega, one_period);
      state = {t.poses.back().x(), t.poses.back().y(), t.poses.back().z(), out.v, out.omega};
    }
    return Eigen::Vector2d(state.x, state.y);
  };
  const Eigen::Vector2d along = drive(4.0), edge = drive(0.0);
  EXPECT_GT(along.y(), 4.0) << "up the plan";
  EXPECT_LT(std::abs(along.x()), 1.0) << "on the plan";
  EXPECT_GT(edge.x(), 3.0) << "lookahead 0: towards where the plan leaves the map";
}

TEST(LocalPlanner, FollowsAPlanThroughAMovingWindowToItsEndOnly) {
  // setPlan(), as the nav_core plugin and the benchmark's route setting use it: a straight plan
  // through the lethal disc to (25, 0), the map a 20 m window that moves with the robot. The
  // goal moves along the plan, the robot goes round the disc, and only the plan's end is
  // reached.
  World world;
  std::vector<Eigen::Vector2d> plan;
  for (int i = 0; i <= 50; ++i) plan.emplace_back(0.5 * i, 0.0);
  LocalPlanner planner{PlannerParams{}};
  planner.setPlan(plan);
  VelocityParams one_period;
  one_period.sim_time = one_period.sim_dt = 0.1;
  RobotState state;
  PlannerOutput out;
  int goals = 0, arc = 0, direct = 0;
  for (int step = 0; step < 1500; ++step) {
    const Cell at = world.mapping.cellOf({state.x, state.y});
    const int r0 = std::clamp(at.row - 20, 0, 40), c0 = std::clamp(at.col - 20, 0, 40);
    const Grid cost = world.cost.block(r0, c0, 40, 40);
    const MaskGrid lethal = world.lethal.block(r0, c0, 40, 40);
    CostMapView view{&cost, &lethal, world.mapping};
    view.mapping.origin = world.mapping.centreOf({r0, c0});
    out = planner.computeVelocity(view, step, state);
    if (out.status == PlannerStatus::kGoalReached) break;
    ASSERT_EQ(out.status, PlannerStatus::kMoving) << out.message << " at step " << step;
    goals += out.replanned;
    arc += out.waypoint.status == WaypointStatus::kArc ? 1 : 0;
    direct += out.waypoint.status == WaypointStatus::kGoal ? 1 : 0;
    const Trajectory t = rollout(state, out.v, out.omega, one_period);
    state = {t.poses.back().x(), t.poses.back().y(), t.poses.back().z(), out.v, out.omega};
    const Cell cell = world.mapping.cellOf({state.x, state.y});
    ASSERT_FALSE(world.lethal(cell.row, cell.col)) << "entered the lethal disc at step " << step;
  }
  EXPECT_EQ(out.status, PlannerStatus::kGoalReached);
  EXPECT_LE((Eigen::Vector2d(state.x, state.y) - plan.back()).norm(), 1.0);
  EXPECT_GT(goals, 1);
  EXPECT_GT(arc, 0) << "the plan's end beyond the window: waypoints on the arc";
  EXPECT_GT(direct, 0) << "the end inside the window: planned to directly";
  EXPECT_EQ(planner.plan().size(), plan.size());
  // The same plan again keeps it; a goal drops it; an empty plan clears the goal.
  planner.setPlan(plan);
  EXPECT_TRUE(planner.goalReached(state));
  planner.setGoal({0.0, 0.0});
  EXPECT_TRUE(planner.plan().empty());
  EXPECT_FALSE(planner.goalReached(state));
  planner.setPlan({});
  EXPECT_EQ(planner.computeVelocity(world.view(), 1, state).status, PlannerStatus::kNoGoal);
}

TEST(PlanLocalGoal, APlanLeavingTheMapIsFollowedByArcWaypoints) {
  // As the nav_core plugin does it: each cycle, the local goal from the plan and the map's
  // bounds. The plan runs straight through the lethal disc and on beyond the map (x = 30 m):
  // the goal lies outside, so every waypoint is chosen on the exploration arc (before, the last
  // plan point inside the map was the goal, and the waypoint was planned to it directly).
  World world;
  const Eigen::AlignedBox2d bounds(Eigen::Vector2d(-10, -20), Eigen::Vector2d(30, 20));
  std::vector<Eigen::Vector2d> plan;
  for (int i = 0; i <= 80; ++i) plan.emplace_back(0.5 * i, 0.0);
  LocalPlanner planner{PlannerParams{}};
  VelocityParams one_period;
  one_period.sim_time = one_period.sim_dt = 0.1;
  RobotState state;
  int arc = 0, direct = 0;
  PlannerOutput out;
  for (int step = 0; step < 350; ++step) {
    const auto goal = planLocalGoal(plan, {state.x, state.y}, bounds);
    ASSERT_TRUE(goal.has_value());
    EXPECT_FALSE(bounds.contains(*goal));
    planner.setGoal(*goal);
    out = planner.computeVelocity(world.view(), 1, state);
    ASSERT_EQ(out.status, PlannerStatus::kMoving) << out.message << " at step " << step;
    const WaypointStatus w = out.waypoint.status;
    arc += (w == WaypointStatus::kArc || w == WaypointStatus::kWidenedArc) ? 1 : 0;
    direct += w == WaypointStatus::kGoal ? 1 : 0;
    const Trajectory t = rollout(state, out.v, out.omega, one_period);
    state = {t.poses.back().x(), t.poses.back().y(), t.poses.back().z(), out.v, out.omega};
    const Cell cell = world.mapping.cellOf({state.x, state.y});
    ASSERT_FALSE(world.lethal(cell.row, cell.col)) << "entered the lethal disc at step " << step;
  }
  EXPECT_EQ(arc, 350) << "every waypoint on the arc";
  EXPECT_EQ(direct, 0);
  EXPECT_GT(state.x, 13.0) << "past the lethal disc";
}

}  // namespace
}  // namespace terp_local_planner
