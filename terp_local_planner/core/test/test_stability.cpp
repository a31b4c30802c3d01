#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "terp_local_planner/critics/tilt_critic.h"
#include "terp_local_planner/rollout.h"
#include "terp_local_planner/stability.h"
#include "terp_local_planner/velocity_stage.h"

namespace terp_local_planner {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Heights z(x, y) of the world at the cell centres of an n x n heading-aligned grid around the
// origin (yaw 0, so the grid frame is the world frame).
template <class F>
Grid heights(int n, double res, F&& z) {
  const CellMapping m = CellMapping::headingAligned(n, res);
  Grid e(n, n);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const Eigen::Vector2d p = m.centreOf({r, c});
      e(r, c) = static_cast<float>(z(p.x(), p.y()));
    }
  }
  return e;
}

TEST(Stability, TiltOfAPlaneAtEveryHeading) {
  const double s = 0.3;  // rising along world x
  const Grid e = heights(40, 0.5, [s](double x, double) { return s * x; });
  const CellMapping m = CellMapping::headingAligned(40, 0.5);
  const WheelContacts w;
  for (const double yaw_deg : {0.0, 90.0, 45.0, 180.0, -120.0}) {
    const double yaw = yaw_deg * kDeg;
    const auto t = predictTilt(e, m, {0.3, -0.2, yaw}, w);
    ASSERT_TRUE(t.has_value());
    const double a = s * std::cos(yaw), b = -s * std::sin(yaw);  // slopes ahead and to the left
    EXPECT_NEAR(t->pitch, -std::atan(a), 1e-6) << yaw_deg;       // facing uphill: nose up (< 0)
    EXPECT_NEAR(t->roll, std::atan(b / std::sqrt(1 + a * a)), 1e-6) << yaw_deg;
  }
  const auto up = predictTilt(e, m, {0, 0, 0}, w);
  EXPECT_LT(up->pitch, 0.0) << "REP 103: nose up is negative pitch";
  const auto side = predictTilt(e, m, {0, 0, -M_PI / 2}, w);  // uphill on the left
  EXPECT_GT(side->roll, 0.0) << "left side up is positive roll";
}

TEST(Stability, AStepUnderTheFrontOrTheLeftWheels) {
  const CellMapping m = CellMapping::headingAligned(80, 0.1);
  const WheelContacts w;  // contacts at +-0.256 m ahead, +-0.285 m to the side
  const Grid front = heights(80, 0.1, [](double x, double) { return x > 0.15 ? 0.3 : 0.0; });
  const auto t = predictTilt(front, m, {0, 0, 0}, w);
  EXPECT_NEAR(t->pitch, -std::atan(0.3 / w.wheelbase), 1e-6);  // 30.4 deg: beyond the limit
  EXPECT_NEAR(t->roll, 0.0, 1e-9);
  const Grid left = heights(80, 0.1, [](double, double y) { return y > 0.15 ? 0.3 : 0.0; });
  const auto u = predictTilt(left, m, {0, 0, 0}, w);
  EXPECT_NEAR(u->roll, std::atan(0.3 / w.track), 1e-6);
  EXPECT_NEAR(u->pitch, 0.0, 1e-9);
}

TEST(Stability, OffTheGridOrOnUnknownGroundThereIsNoTilt) {
  const CellMapping m = CellMapping::headingAligned(40, 0.5);
  Grid e = Grid::Zero(40, 40);
  // Row 0's centre lies 10 m ahead; the grid ends half a cell beyond it.
  EXPECT_FALSE(predictTilt(e, m, {10.1, 0, 0}, WheelContacts{}).has_value());  // front wheels off
  EXPECT_TRUE(predictTilt(e, m, {9.9, 0, 0}, WheelContacts{}).has_value());    // in the half cell
  e.setConstant(std::numeric_limits<float>::quiet_NaN());
  EXPECT_FALSE(predictTilt(e, m, {0, 0, 0}, WheelContacts{}).has_value());
  EXPECT_FALSE(groundHeight(Grid(), m, {0, 0}).has_value());
}

TEST(Stability, FilledInContactsAreNotRead) {
  // A 0.3 slope, but the cells under the front left wheel were not measured and the fill gave
  // them 1 m more (behind a crest, the crest's height).
  const double s = 0.3;
  const CellMapping m = CellMapping::headingAligned(80, 0.1);
  Grid e = heights(80, 0.1, [s](double x, double) { return s * x; });
  MaskGrid observed = MaskGrid::Constant(80, 80, true);
  const WheelContacts w;
  const Eigen::Vector3d pose{0, 0, 0};
  const auto truth = predictTilt(e, m, pose, w);
  ASSERT_TRUE(truth.has_value());
  const auto all_measured = predictTilt(e, m, pose, w, &observed);
  ASSERT_TRUE(all_measured.has_value());
  EXPECT_NEAR(all_measured->pitch, truth->pitch, 1e-9);
  EXPECT_NEAR(all_measured->roll, truth->roll, 1e-9);
  for (int r = 0; r < 80; ++r) {
    for (int c = 0; c < 80; ++c) {
      const Eigen::Vector2d p = m.centreOf({r, c});
      if (p.x() > 0.1 && p.y() > 0.1) {  // around the front left contact (0.256, 0.285)
        observed(r, c) = false;
        e(r, c) += 1.0f;
      }
    }
  }
  const auto filled = predictTilt(e, m, pose, w);
  EXPECT_GT(std::abs(filled->roll - truth->roll), 20 * kDeg) << "the fill read as ground";
  const auto measured = predictTilt(e, m, pose, w, &observed);
  ASSERT_TRUE(measured.has_value()) << "three measured contacts fix the plane";
  EXPECT_NEAR(measured->pitch, truth->pitch, 1e-6);
  EXPECT_NEAR(measured->roll, truth->roll, 1e-6);
  EXPECT_FALSE(groundHeight(e, m, {0.256, 0.285}, &observed).has_value());
  EXPECT_NEAR(*groundHeight(e, m, {-0.256, 0.285}, &observed), s * -0.256, 1e-6);
  // Both front contacts unmeasured: two points do not fix a plane.
  for (int r = 0; r < 80; ++r) {
    for (int c = 0; c < 80; ++c) {
      if (m.centreOf({r, c}).x() > 0.1) observed(r, c) = false;
    }
  }
  EXPECT_FALSE(predictTilt(e, m, pose, w, &observed).has_value());
}

struct SlopeScene {
  Grid cost = Grid::Zero(80, 80);
  MaskGrid lethal = MaskGrid::Constant(80, 80, false);
  Grid elevation;
  CriticContext context() const {
    CriticContext c;
    c.map.cost = &cost;
    c.map.lethal = &lethal;
    c.map.elevation = &elevation;
    c.map.mapping = CellMapping::headingAligned(80, 0.1);
    c.waypoint = {3.0, 0.0};
    return c;
  }
};

TEST(TiltCritic, ARolloutOntoASideSlopeIsInfeasibleTheSameUpTheFallLineFeasible) {
  VelocityParams p;  // limits with the margin: roll 20 deg, pitch 25 deg
  p.max_roll = 25.0;
  p.max_pitch = 30.0;
  p.tilt_margin = 5.0;
  const double s = std::tan(22.0 * kDeg);  // 22 deg ground beyond x = 0.3 m
  const RobotState start{0, 0, 0, 0.6, 0};
  const Trajectory straight = rollout(start, 0.6, 0.0, p);  // 0.9 m ahead in 1.5 s
  SlopeScene side, fall;
  side.elevation = heights(80, 0.1, [s](double x, double y) { return x > 0.3 ? s * y : 0.0; });
  fall.elevation =
      heights(80, 0.1, [s](double x, double) { return x > 0.3 ? s * (x - 0.3) : 0.0; });
  TiltCritic critic(1.0, p);
  const CriticContext across = side.context(), up = fall.context();
  critic.prepare(across, start);
  EXPECT_LT(critic.score(straight, across), 0.0) << "22 deg of roll > 20 deg";
  critic.prepare(up, start);
  const double cost = critic.score(straight, up);
  EXPECT_GE(cost, 0.0) << "22 deg of pitch < 25 deg";
  EXPECT_LT(cost, 1.0);
  const Trajectory stand = rollout(start, 0.0, 0.0, p);
  EXPECT_DOUBLE_EQ(critic.score(stand, up), 0.0) << "flat where it stands";
  CriticContext blind = up;
  blind.map.elevation = nullptr;
  critic.prepare(blind, start);
  EXPECT_DOUBLE_EQ(critic.score(straight, blind), 0.0) << "no elevation: nothing to judge";
}

TEST(TiltCritic, FilledInGroundIsNotJudgedWhenTheMaskIsGiven) {
  VelocityParams p;  // 25 deg limits with the margin
  SlopeScene scene;
  // Flat where it was measured (x < 0.5 m); beyond, the fill's 0.3 m ledge under the right
  // wheels, which reads as 30 deg of roll.
  scene.elevation = heights(80, 0.1, [](double x, double y) { return x > 0.5 && y < 0 ? 0.3 : 0; });
  MaskGrid observed = MaskGrid::Constant(80, 80, true);
  const CellMapping m = CellMapping::headingAligned(80, 0.1);
  for (int r = 0; r < 80; ++r) {
    for (int c = 0; c < 80; ++c) observed(r, c) = m.centreOf({r, c}).x() < 0.5;
  }
  const RobotState start{0, 0, 0, 0.6, 0};
  const Trajectory straight = rollout(start, 0.6, 0.0, p);
  CriticContext c = scene.context();
  TiltCritic unmasked(1.0, p);
  unmasked.prepare(c, start);
  EXPECT_LT(unmasked.score(straight, c), 0.0) << "without the mask the ledge is read";
  c.map.observed = &observed;
  TiltCritic masked(1.0, p);
  masked.prepare(c, start);
  EXPECT_GE(masked.score(straight, c), 0.0) << "filled-in cells are not ground";
  p.tilt_observed_only = false;
  TiltCritic reads_all(1.0, p);
  reads_all.prepare(c, start);
  EXPECT_LT(reads_all.score(straight, c), 0.0) << "tilt_observed_only false reads every cell";
}

TEST(TiltCritic, ARobotAlreadyBeyondTheLimitMayLeaveButNotTiltFurther) {
  VelocityParams p;  // 25 deg limits with the margin
  SlopeScene scene;
  // A side slope of 27 deg where the robot stands, 5 deg steeper per metre ahead.
  scene.elevation =
      heights(80, 0.1, [](double x, double y) { return y * std::tan((27.0 + 5.0 * x) * kDeg); });
  const CriticContext c = scene.context();
  const RobotState start{0, 0, 0, 0.3, 0};
  TiltCritic critic(1.0, p);
  critic.prepare(c, start);
  EXPECT_NEAR(critic.rollLimit(), 27.0 * kDeg, 0.2 * kDeg);
  EXPECT_NEAR(critic.pitchLimit(), 25.0 * kDeg, 1e-9);
  EXPECT_GE(critic.score(rollout(start, 0.0, 0.0, p), c), 0.0) << "no worse than now";
  EXPECT_GE(critic.score(rollout(start, 0.0, 0.4, p), c), 0.0) << "turning uphill rolls less";
  EXPECT_LT(critic.score(rollout(start, 0.3, 0.0, p), c), 0.0) << "ahead it rolls further";
}

TEST(TiltCritic, TheStageRefusesAnElevationGridOrMaskOfAnotherShape) {
  SlopeScene scene;
  scene.elevation = Grid::Zero(40, 40);
  VelocityStage stage{VelocityParams{}};
  const VelocityCommand cmd = stage.compute(RobotState{}, scene.context());
  EXPECT_EQ(cmd.status, VelocityStatus::kInvalidInput);
  EXPECT_NE(cmd.message.find("elevation"), std::string::npos) << cmd.message;
  scene.elevation = Grid::Zero(80, 80);
  const MaskGrid observed = MaskGrid::Constant(40, 40, true);
  CriticContext c = scene.context();
  c.map.observed = &observed;
  const VelocityCommand masked = stage.compute(RobotState{}, c);
  EXPECT_EQ(masked.status, VelocityStatus::kInvalidInput);
  EXPECT_NE(masked.message.find("observed"), std::string::npos) << masked.message;
}

}  // namespace
}  // namespace terp_local_planner
