#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "terp_local_planner/kinematic_husky.h"
#include "terp_local_planner/stability.h"

namespace terp_local_planner {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kRes = 0.1;       // [m]
constexpr double kOrigin = -10.0;  // [m] the grid spans -10 .. 10 m both ways

// A 20 m x 20 m height grid, heights(iy, ix) = z(x, y) at the samples.
template <class F>
Grid terrain(F&& z) {
  const int n = 201;
  Grid h(n, n);
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix)
      h(iy, ix) = static_cast<float>(z(kOrigin + ix * kRes, kOrigin + iy * kRes));
  }
  return h;
}

CellMapping terrainMapping() {
  CellMapping m;
  m.origin = {kOrigin, kOrigin};
  m.row_step = {0.0, kRes};
  m.col_step = {kRes, 0.0};
  return m;
}

TEST(RestOnGround, APlaneGivesItsSlopesAndNoProtrusion) {
  const double s = std::tan(20 * kDeg);
  const Grid h = terrain([s](double x, double) { return s * x; });
  const BodyGeometry body;
  for (const double yaw_deg : {0.0, 90.0, 30.0, -135.0}) {
    const double yaw = yaw_deg * kDeg;
    const auto st = restOnGround(h, terrainMapping(), {1.0, 2.0, yaw}, body);
    ASSERT_TRUE(st.has_value());
    EXPECT_NEAR(st->z, s * 1.0, 1e-5);
    EXPECT_NEAR(st->slope_ahead, s * std::cos(yaw), 1e-5);
    EXPECT_NEAR(st->slope_left, -s * std::sin(yaw), 1e-5);
    const auto tilt = predictTilt(h, terrainMapping(), {1.0, 2.0, yaw}, body.wheels);
    EXPECT_DOUBLE_EQ(st->tilt.roll, tilt->roll) << "one tilt model";
    EXPECT_DOUBLE_EQ(st->tilt.pitch, tilt->pitch);
    EXPECT_NEAR(st->protrusion, 0.0, 1e-5);
    EXPECT_EQ(st->protrusion_samples, body.samples_along * body.samples_across);
  }
}

TEST(RestOnGround, ABlockBetweenTheWheelsRisesUnderTheChassis) {
  // A 0.6 m x 0.2 m block in the middle: no wheel stands on it, the box passes over it.
  for (const double height : {0.1, 0.2}) {
    const Grid h = terrain([height](double x, double y) {
      return std::abs(x) <= 0.1 && std::abs(y) <= 0.3 ? height : 0.0;
    });
    const auto st = restOnGround(h, terrainMapping(), {0, 0, 0}, BodyGeometry{});
    ASSERT_TRUE(st.has_value());
    EXPECT_NEAR(st->z, 0.0, 1e-9);
    EXPECT_NEAR(st->tilt.roll, 0.0, 1e-9);
    EXPECT_NEAR(st->tilt.pitch, 0.0, 1e-9);
    EXPECT_NEAR(st->protrusion, height, 1e-6);
  }
}

TEST(RestOnGround, AWheelWithARadiusClimbsAKerbBeforeItsAxleIsOverIt) {
  // A 0.1 m kerb whose foot lies 0.1 m ahead of the front axles (at x = 0.356 m; the grid's
  // bilinear ramp spans 0.3 .. 0.4 m).
  const Grid h = terrain([](double x, double) { return x >= 0.4 ? 0.1 : 0.0; });
  BodyGeometry points;
  const auto flat = restOnGround(h, terrainMapping(), {0, 0, 0}, points);
  EXPECT_NEAR(flat->tilt.pitch, 0.0, 1e-9) << "point contacts: the kerb is not under them yet";
  BodyGeometry rims = points;
  rims.wheel_radius = 0.17775;
  const auto lifted = restOnGround(h, terrainMapping(), {0, 0, 0}, rims);
  // The rim reaches the kerb's top 0.144 m ahead of the axle (x = 0.4 m), where it stands
  // r - sqrt(r^2 - 0.144^2) = 0.073 m above the wheel's lowest point: the front contacts rise by
  // 0.1 - 0.073 = 0.027 m at least (more on the ramp before it).
  const double front_rise = lifted->slope_ahead * points.wheels.wheelbase;  // rear ones stay
  EXPECT_LT(lifted->tilt.pitch, 0.0) << "nose up";
  EXPECT_GT(front_rise, 0.027 - 1e-6);
  EXPECT_LT(front_rise, 0.1);
  // Standing on the flat, a rim changes nothing.
  const auto plain = restOnGround(Grid::Zero(201, 201), terrainMapping(), {0, 0, 0}, rims);
  EXPECT_NEAR(plain->z, 0.0, 1e-12);
  EXPECT_NEAR(plain->tilt.pitch, 0.0, 1e-12);
}

TEST(RestOnGround, ARigidBodyStaysLevelOnThreeWheelsOverADrop) {
  // A 0.3 m deep pit under the front right wheel only.
  const Grid h = terrain([](double x, double y) { return x > 0.15 && y < -0.15 ? -0.3 : 0.0; });
  BodyGeometry plane;
  const auto averaged = restOnGround(h, terrainMapping(), {0, 0, 0}, plane);
  EXPECT_GT(std::abs(averaged->tilt.roll), 10 * kDeg) << "the plane follows the wheel halfway";
  BodyGeometry rigid;
  rigid.rigid = true;
  const auto s = restOnGround(h, terrainMapping(), {0, 0, 0}, rigid);
  EXPECT_NEAR(s->tilt.roll, 0.0, 1e-9) << "the other three carry it; the wheel hangs";
  EXPECT_NEAR(s->tilt.pitch, 0.0, 1e-9);
  EXPECT_NEAR(s->z, 0.0, 1e-9);
  EXPECT_NEAR(averaged->z, -0.075, 1e-6);
  // Twisted ground (z = k x y): both diagonals' pairs stand on it, the body on the higher.
  const double k = 0.5;
  const Grid twist = terrain([k](double x, double y) { return k * x * y; });
  const auto t = restOnGround(twist, terrainMapping(), {0, 0, 0}, rigid);
  const double corner = k * 0.256 * 0.2854;  // front left and rear right stand this high
  EXPECT_NEAR(t->z, corner, 1e-5);
  EXPECT_NEAR(restOnGround(twist, terrainMapping(), {0, 0, 0}, plane)->z, 0.0, 1e-5);
}

TEST(RestOnGround, OffTheGridThereIsNoStance) {
  const Grid h = Grid::Zero(201, 201);
  EXPECT_FALSE(restOnGround(h, terrainMapping(), {10.0, 0, 0}, BodyGeometry{}).has_value());
  BodyGeometry bad;
  bad.samples_across = 1;
  EXPECT_THROW(restOnGround(h, terrainMapping(), {0, 0, 0}, bad), std::invalid_argument);
  BodyGeometry negative;
  negative.wheel_radius = -0.1;
  EXPECT_THROW(restOnGround(h, terrainMapping(), {0, 0, 0}, negative), std::invalid_argument);
}

TEST(KinematicHusky, DrivesAsCommandedOnFlatGround) {
  KinematicHusky robot(Grid::Zero(201, 201), kOrigin, kOrigin, kRes);
  robot.reset(0, 0, 0);
  for (int i = 0; i < 10; ++i) robot.step(0.5, 0.0);
  EXPECT_NEAR(robot.state().x, 0.5, 1e-9);
  EXPECT_NEAR(robot.state().y, 0.0, 1e-9);
  EXPECT_NEAR(robot.state().t, 1.0, 1e-9);
  // A full circle at 0.5 m/s, 0.5 rad/s (radius 1 m) comes back to where it began.
  const int steps = static_cast<int>(std::round(2 * M_PI / 0.5 / 0.1));
  const double x0 = robot.state().x;
  for (int i = 0; i < steps; ++i) robot.step(0.5, 0.5);
  EXPECT_NEAR(robot.state().x, x0, 0.02);
  EXPECT_NEAR(robot.state().y, 0.0, 0.02);
  EXPECT_FALSE(robot.state().chassis_contact);
  // Clipped to the limits.
  robot.step(5.0, -9.0);
  EXPECT_DOUBLE_EQ(robot.state().v, robot.params().max_v);
  EXPECT_DOUBLE_EQ(robot.state().omega, -robot.params().max_omega);
}

TEST(KinematicHusky, ClimbsAPlaneAlongTheGround) {
  const double slope = 20 * kDeg;
  KinematicHusky robot(terrain([slope](double x, double) { return std::tan(slope) * x; }), kOrigin,
                       kOrigin, kRes);
  robot.reset(0, 0, 0);
  for (int i = 0; i < 10; ++i) robot.step(0.5, 0.0);
  EXPECT_NEAR(robot.state().x, 0.5 * std::cos(slope), 1e-4);  // 0.5 m along the ground
  EXPECT_NEAR(robot.state().pitch, -slope, 1e-5) << "nose up";
  EXPECT_NEAR(robot.state().up_z, std::cos(slope), 1e-5);
}

TEST(KinematicHusky, SlidesDownASideSlopeSteeperThanItsWheelsHold) {
  // Facing +x on ground rising along +y (left side up): downhill is to its right (-y).
  for (const double slope_deg : {10.0, 25.0}) {
    const double slope = std::tan(slope_deg * kDeg);
    KinematicHusky robot(terrain([slope](double, double y) { return slope * y; }), kOrigin, kOrigin,
                         kRes);
    robot.reset(0, 0, 0);
    for (int i = 0; i < 10; ++i) robot.step(0.5, 0.0);
    const double excess = std::max(0.0, slope - robot.params().lateral_friction);
    EXPECT_NEAR(robot.state().y, -robot.params().slip_gain * excess * 1.0, 1e-3) << slope_deg;
    EXPECT_NEAR(robot.state().x, 0.5, 1e-3);
  }
  KinematicHuskyParams no_slip;
  no_slip.slip_gain = 0;
  KinematicHusky robot(terrain([](double, double y) { return std::tan(25 * kDeg) * y; }), kOrigin,
                       kOrigin, kRes, no_slip);
  robot.reset(0, 0, 0);
  for (int i = 0; i < 10; ++i) robot.step(0.5, 0.0);
  EXPECT_NEAR(robot.state().y, 0.0, 1e-9);
}

TEST(KinematicHusky, AWallMeetsTheBumperBeforeTheWheels) {
  KinematicHusky robot(terrain([](double x, double) { return x >= 1.0 && x <= 1.4 ? 0.5 : 0.0; }),
                       kOrigin, kOrigin, kRes);
  robot.reset(0, 0, 0);
  EXPECT_FALSE(robot.state().chassis_contact);
  double x_at_contact = 0;
  for (int i = 0; i < 20 && x_at_contact == 0; ++i) {
    if (robot.step(0.3, 0.0).chassis_contact) x_at_contact = robot.state().x;
  }
  ASSERT_GT(x_at_contact, 0.0) << "never touched the wall";
  // The box's front edge (0.504 m ahead) reaches the wall's ramp first; the front wheels
  // (0.256 m ahead) are still on the flat.
  EXPECT_GT(x_at_contact + 0.5037, 0.9);
  EXPECT_LT(x_at_contact + 0.256, 0.9);
  EXPECT_NEAR(robot.state().pitch, 0.0, 1e-9);
}

TEST(KinematicHusky, TouchesTheDiscsItsBodyOrWheelsReach) {
  KinematicHusky robot(Grid::Zero(201, 201), kOrigin, kOrigin, kRes);
  robot.reset(0, 0, M_PI / 2);  // facing +y: ahead is +y, the left side -x
  // 0.3 m discs: 0.9 m ahead (0.10 m clear of the bumper), 0.6 m to the right (0.26 m from the
  // wheels' outer face, 0.31 m from the chassis: the wheels touch it), 2 m behind.
  robot.setDiscs({{0.0, 0.9, 0.3}, {0.6, 0.0, 0.3}, {0.0, -2.0, 0.3}});
  EXPECT_EQ(robot.state().touched, std::vector<int>{1});
  robot.step(0.2, 0.0);  // 2 cm: 0.08 m clear
  robot.step(1.0, 0.0);  // 10 cm more: into it
  EXPECT_EQ(robot.state().touched, (std::vector<int>{0, 1}));
  EXPECT_THROW(robot.setDiscs({{0, 0, 0}}), std::invalid_argument);
}

TEST(KinematicHusky, StopsAtTheEdgeOfTheGrid) {
  KinematicHusky robot(Grid::Zero(201, 201), kOrigin, kOrigin, kRes);
  robot.reset(9.0, 0, 0);
  for (int i = 0; i < 40; ++i) robot.step(1.0, 0.0);
  EXPECT_LT(robot.state().x + 0.256, 10.0 + kRes / 2 + 1e-9) << "the front wheels stay on it";
  EXPECT_GT(robot.state().x, 9.6);
  EXPECT_DOUBLE_EQ(robot.state().v, 0.0);
  EXPECT_THROW(robot.reset(10.0, 0, 0), std::invalid_argument);
  EXPECT_THROW(robot.step(std::nan(""), 0), std::invalid_argument);
  KinematicHuskyParams bad;
  bad.substeps = 0;
  EXPECT_THROW(KinematicHusky(Grid::Zero(201, 201), kOrigin, kOrigin, kRes, bad),
               std::invalid_argument);
  EXPECT_THROW(KinematicHusky(Grid::Zero(1, 5), 0, 0, kRes), std::invalid_argument);
}

TEST(TerrainSampler, ReadsTheHighestSubSampleOfEachCell) {
  const int n = 201;
  const double s = 0.25;  // rising along +x
  TerrainSampler::Heights h(n, n);
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) h(iy, ix) = s * (kOrigin + ix * kRes);
  }
  const TerrainSampler sampler(h, kOrigin, kOrigin, kRes);
  EXPECT_NEAR(sampler.heightAt(1.23, -4.56), s * 1.23, 1e-12);
  EXPECT_TRUE(std::isnan(sampler.heightAt(10.01, 0.0)));
  EXPECT_FALSE(std::isnan(sampler.heightAt(10.0, -10.0)));
  // A 10 x 10 grid of 0.5 m cells around (8, 0) facing +x: its rows 0-2 reach beyond x = 10 m.
  const auto e = sampler.maxElevation(10, 0.5, 3, 8.0, 0.0, 0.0, 1.0);
  const CellMapping m = CellMapping::headingAligned(10, 0.5, 8.0, 0.0, 0.0);
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 10; ++c) {
      const double front = m.centreOf({r, c}).x() + 0.5 / 3;  // the sub-cells furthest ahead
      EXPECT_EQ(e.observed(r, c), front <= 10.0) << r << ", " << c;
      if (e.observed(r, c)) EXPECT_NEAR(e.elevation(r, c), s * front - 1.0, 1e-6);
      if (!e.observed(r, c)) EXPECT_EQ(e.elevation(r, c), 0.0f);
    }
  }
  EXPECT_THROW(sampler.maxElevation(10, 0.5, 0, 0, 0, 0, 0), std::invalid_argument);
  EXPECT_THROW(TerrainSampler(TerrainSampler::Heights::Zero(1, 3), 0, 0, 1), std::invalid_argument);
}

}  // namespace
}  // namespace terp_local_planner
