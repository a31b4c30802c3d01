// The terrain frame on its way from the cost-map node to the planner node (no master needed):
// the planner's map built from the message, after serialization, equals cell for cell the map
// the benchmark hands the planner in process for the same cloud and pose; a malformed message
// is refused with its reason.
#include <gtest/gtest.h>
#include <ros/serialization.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "terp_costmap_layer/scan_simulator.h"
#include "terp_costmap_layer/terrain_costmap_ros.h"
#include "terp_local_planner/planner_conversions.h"

namespace terp_local_planner {
namespace {

namespace tcl = terp_costmap_layer;

// Uneven ground with a 1 m block: lethal cells, slopes, steps and unobserved cells in one frame.
double ground(double x, double y) {
  const double block = (x > 4.0 && x < 5.0 && std::abs(y - 1.0) < 1.0) ? 1.0 : 0.0;
  return 0.3 * std::sin(0.4 * x) * std::cos(0.3 * y) + block;
}

struct Frames {
  tcl::TerrainFrame frame;
  PlannerMap in_process;  // what the Python bindings build from the frame's arrays
};

Frames computeFrame() {
  tcl::TerrainCostmap costmap{tcl::TerrainCostmapParams{}};  // TERP's defaults, uniform attention
  const tcl::RobotPose pose{1.3, -0.7, 0.0, 0.4};
  tcl::RobotPose sensor = pose;
  sensor.z = ground(pose.x, pose.y) + 0.6;
  costmap.addCloud(tcl::simulateScan(ground, sensor), pose);
  Frames f{costmap.compute(pose), {}};
  const auto& e = f.frame.elevation;
  f.in_process =
      makePlannerMap(f.frame.cost.scaled, f.frame.cost.lethal,
                     e.geometry.placedAt(pose.x, pose.y, pose.yaw), e.elevation, e.observed);
  return f;
}

terp::TerrainFrame overTheWire(const terp::TerrainFrame& msg) {
  namespace ser = ros::serialization;
  std::vector<std::uint8_t> buffer(ser::serializationLength(msg));
  ser::OStream out(buffer.data(), static_cast<std::uint32_t>(buffer.size()));
  ser::serialize(out, msg);
  terp::TerrainFrame back;
  ser::IStream in(buffer.data(), static_cast<std::uint32_t>(buffer.size()));
  ser::deserialize(in, back);
  return back;
}

TEST(TerrainFrame, ThePlannersMapFromTheMessageIsTheInProcessOne) {
  const Frames f = computeFrame();
  ASSERT_GT(f.frame.cost.lethal.count(), 0) << "the block must give lethal cells";
  ASSERT_GT((!f.frame.elevation.observed.array()).count(), 0) << "and unobserved ones";
  const PlannerMap ros =
      fromTerrainFrame(overTheWire(tcl::toTerrainFrameMsg(f.frame, "odom", ros::Time(12, 5))));
  const PlannerMap& local = f.in_process;
  EXPECT_TRUE((ros.cost.array() == local.cost.array()).all());
  EXPECT_TRUE((ros.lethal.array() == local.lethal.array()).all());
  ASSERT_TRUE(ros.hasElevation() && ros.observed);
  EXPECT_TRUE((ros.elevation->array() == local.elevation->array()).all());
  EXPECT_TRUE((ros.observed->array() == local.observed->array()).all());
  EXPECT_EQ(ros.mapping.origin, local.mapping.origin);
  EXPECT_EQ(ros.mapping.row_step, local.mapping.row_step);
  EXPECT_EQ(ros.mapping.col_step, local.mapping.col_step);

  // And so the planner does the same on both: same status, same command, same waypoint.
  const RobotState state{1.3, -0.7, 0.4, 0.3, 0.0};
  LocalPlanner a{PlannerParams{}}, b{PlannerParams{}};
  a.setGoal({9.0, 2.0});
  b.setGoal({9.0, 2.0});
  const PlannerOutput oa = a.computeVelocity(ros.view(), 1, state, {});
  const PlannerOutput ob = b.computeVelocity(local.view(), 1, state, {});
  EXPECT_EQ(oa.status, ob.status);
  EXPECT_EQ(oa.v, ob.v);
  EXPECT_EQ(oa.omega, ob.omega);
  EXPECT_EQ(oa.waypoint.waypoint, ob.waypoint.waypoint);
  EXPECT_GT(oa.work(), 0u);
}

// `mutate` applied to a good message makes fromTerrainFrame() refuse it, naming `reason`.
template <class Mutate>
void expectRefused(Mutate&& mutate, const std::string& reason) {
  terp::TerrainFrame msg = tcl::toTerrainFrameMsg(computeFrame().frame, "odom", ros::Time(1, 0));
  ASSERT_NO_THROW(fromTerrainFrame(msg));
  mutate(msg);
  try {
    fromTerrainFrame(msg);
    ADD_FAILURE() << "accepted; expected a refusal naming '" << reason << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
  }
}

TEST(TerrainFrame, MalformedMessagesAreRefusedWithTheirReason) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  expectRefused([](auto& m) { m.cost.pop_back(); }, "cost has 1599 values for 40 x 40");
  expectRefused([](auto& m) { m.lethal.clear(); }, "lethal has 0 values");
  expectRefused([](auto& m) { m.elevation.push_back(0.f); }, "elevation has 1601 values");
  expectRefused([](auto& m) { m.observed.resize(4); }, "observed has 4 values");
  expectRefused([](auto& m) { m.size = 41; }, "size 41 is not an even number");
  expectRefused([](auto& m) { m.size = 0; }, "size 0");
  expectRefused([](auto& m) { m.resolution = 0.0; }, "resolution");
  expectRefused([](auto& m) { m.resolution = std::nan(""); }, "resolution");
  expectRefused([](auto& m) { m.yaw = std::nan(""); }, "pose is not finite");
  expectRefused([nan](auto& m) { m.elevation[77] = nan; }, "elevation has a NaN or infinite");
  expectRefused([inf](auto& m) { m.cost[3] = inf; }, "cost has a NaN or infinite");
  expectRefused([](auto& m) { m.cost[3] = -1.f; }, "cost has a negative cell");
}

}  // namespace
}  // namespace terp_local_planner

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
