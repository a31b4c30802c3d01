#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "grid_io.h"
#include "terp_costmap_layer/attention_model.h"
#include "terp_costmap_layer/scan_simulator.h"
#include "terp_costmap_layer/terrain_costmap.h"

namespace terp_costmap_layer {
namespace {

using test::fixturePath;
using test::readGrid;

#define REQUIRE_TORCH()                                                  \
  if (!torchScriptSupported()) GTEST_SKIP() << "built without libtorch"; \
  static_assert(true, "")

std::string loadError(const std::string& path) {
  try {
    loadTorchScriptAttention(path, 40);
  } catch (const ModelLoadError& e) {
    return e.what();
  }
  return "";
}

TEST(AttentionModel, UniformIsOnesAndFixedReturnsItsMask) {
  UniformAttention uniform;
  EXPECT_TRUE(uniform.compute(Grid::Random(6, 6)).isOnes());
  Grid mask = Grid::Random(4, 4);
  FixedAttention fixed(mask);
  EXPECT_EQ(fixed.compute(Grid::Zero(4, 4)), mask);
  EXPECT_THROW(fixed.compute(Grid::Zero(5, 5)), std::invalid_argument);
}

TEST(AttentionModel, BuildWithoutTorchSaysSo) {
  EXPECT_EQ(torchScriptSupported(), static_cast<bool>(TERP_TORCH_FOUND));
  if (!torchScriptSupported()) {
    EXPECT_NE(loadError(fixturePath("attention_fixture.pt")).find("no libtorch"),
              std::string::npos);
  }
}

TEST(TorchScriptAttention, FixtureMatchesThePythonGoldenPair) {
  REQUIRE_TORCH();
  auto model = loadTorchScriptAttention(fixturePath("attention_fixture.pt"), 40);
  const Grid input = readGrid(fixturePath("attention_fixture.golden_input.txt"));
  const Grid expected = readGrid(fixturePath("attention_fixture.golden_output.txt"));
  const Grid a = model->compute(input);
  EXPECT_LT((a - expected).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_GT(a.maxCoeff() - a.minCoeff(), 0.1f) << "the fixture mask is not constant";
  EXPECT_NE(model->description().find("attention_fixture.pt"), std::string::npos);
  EXPECT_THROW(model->compute(Grid::Zero(20, 20)), std::invalid_argument);
}

TEST(TorchScriptAttention, MissingFileErrorNamesFileAndShapes) {
  REQUIRE_TORCH();
  const std::string msg = loadError("/nonexistent/model.pt");
  EXPECT_NE(msg.find("'/nonexistent/model.pt' does not exist"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(1, 1, 40, 40)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(1, 40, 40)"), std::string::npos) << msg;
}

TEST(TorchScriptAttention, CorruptFileErrorNamesFile) {
  REQUIRE_TORCH();
  const std::string path = ::testing::TempDir() + "terp_corrupt_model.pt";
  std::ofstream(path) << "this is not a TorchScript archive";
  const std::string msg = loadError(path);
  std::remove(path.c_str());
  EXPECT_NE(msg.find("'" + path + "' is not a loadable TorchScript file"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("(1, 1, 40, 40)"), std::string::npos) << msg;
}

TEST(TorchScriptAttention, WrongOutputShapeIsRejectedAtLoad) {
  REQUIRE_TORCH();
  const std::string msg = loadError(fixturePath("wrong_shape_model.pt"));  // returns F_ref
  EXPECT_NE(msg.find("returned shape [1, 8, 40, 40]"), std::string::npos) << msg;
  EXPECT_NE(msg.find("wrong_shape_model.pt"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(1, 40, 40)"), std::string::npos) << msg;
}

TEST(TerrainCostmap, GoldenElevationThroughTheWholeChain) {
  REQUIRE_TORCH();
  TerrainCostmapParams p;
  p.attention.attention_model = fixturePath("attention_fixture.pt");
  TerrainCostmap costmap(p);
  ElevationMap e;
  e.geometry = {40, 0.5};
  e.elevation = readGrid(fixturePath("terrain_elevation.txt"));
  e.observed = MaskGrid::Constant(40, 40, true);
  const TerrainFrame f = costmap.computeFromElevation(e);
  const auto maxDiff = [](const Grid& a, const Grid& b) { return (a - b).cwiseAbs().maxCoeff(); };
  EXPECT_LT(
      maxDiff(f.normalized_elevation, readGrid(fixturePath("terrain_normalized_elevation.txt"))),
      1e-6f);
  EXPECT_LT(maxDiff(f.gradient, readGrid(fixturePath("terrain_gradient.txt"))), 1e-5f);
  EXPECT_LT(maxDiff(f.attention, readGrid(fixturePath("attention_fixture.golden_output.txt"))),
            1e-5f);
  EXPECT_LT(maxDiff(f.cost.scaled, readGrid(fixturePath("terrain_cost_scaled.txt"))), 1e-3f);
  EXPECT_EQ(f.heading_gradient.size(), 20);
}

TEST(TerrainCostmap, ScanOfABoxMakesItLethalAndLeavesFlatGroundFree) {
  // Flat ground with a 1 m box 5-6 m ahead; uniform attention (TERP without attention).
  const HeightField terrain = [](double x, double y) {
    return (x > 5.0 && x < 6.0 && std::abs(y) < 1.0) ? 1.0 : 0.0;
  };
  TerrainCostmap costmap(TerrainCostmapParams{});
  const RobotPose pose{0, 0, 0, 0};
  const PointMatrix scan = simulateScan(terrain, RobotPose{0, 0, 0.6, 0});
  EXPECT_GT(scan.rows(), 5000);
  costmap.addCloud(scan, pose);
  const TerrainFrame f = costmap.compute(pose);
  const GridGeometry& g = f.elevation.geometry;
  // The sensor (0.6 m) sees the box's front face at x = 5 m, not its top: the cell of the face is
  // observed, with the highest face hit within one ring spacing (2 deg at 5 m) of the top edge.
  const int box_row = g.forwardToRow(5.05), box_col = g.leftToCol(0.0);
  EXPECT_TRUE(f.elevation.observed(box_row, box_col));
  EXPECT_NEAR(f.elevation.elevation(box_row, box_col), 1.0, 0.18);
  EXPECT_FALSE(f.elevation.observed(g.forwardToRow(5.7), box_col)) << "occluded behind the face";
  EXPECT_TRUE(f.cost.lethal(box_row, box_col));
  EXPECT_EQ(f.costmap_values(box_row, box_col), costmap_values::kLethal);
  EXPECT_FALSE(f.elevation.observed(g.centre(), g.centre())) << "VLP-16 blind spot at the robot";
  EXPECT_FALSE(f.cost.lethal(g.centre(), g.centre()));
  EXPECT_EQ(f.costmap_values(g.forwardToRow(-5.0), box_col), costmap_values::kFree);
  EXPECT_GT(f.timings.total(), 0.0);
}

TEST(TerrainCostmap, EmptyCloudIsAllUnobservedAndNothingLethal) {
  TerrainCostmapParams p;
  p.cost.unknown_cells = "no_information";
  TerrainCostmap costmap(p);
  costmap.addCloud(PointMatrix(0, 3), RobotPose{});
  const TerrainFrame f = costmap.compute(RobotPose{});
  EXPECT_FALSE(f.elevation.observed.any());
  EXPECT_FALSE(f.cost.lethal.any());
  EXPECT_TRUE((f.costmap_values.array() == costmap_values::kNoInformation).all());
}

TEST(TerrainCostmap, BadModelPathFailsAtConstruction) {
  REQUIRE_TORCH();
  TerrainCostmapParams p;
  p.attention.attention_model = "/nonexistent/attention.pt";
  EXPECT_THROW(TerrainCostmap{p}, ModelLoadError);
}

}  // namespace
}  // namespace terp_costmap_layer
