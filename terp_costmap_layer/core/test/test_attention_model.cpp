#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "golden_tolerance.h"
#include "terp_costmap_layer/attention_model.h"
#include "test_support.h"

namespace terp_costmap_layer {
namespace {

using test::fixturePath;
using test::readGrid;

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

/// Loads `stem`.pt and reproduces its golden pair (written by the Python export) within the
/// tolerance the export derived from the network's float32 sums.
void expectGoldenPair(const std::string& stem) {
  auto model = loadTorchScriptAttention(stem + ".pt", 40);
  const Grid input = readGrid(stem + ".golden_input.txt");
  const Grid expected = readGrid(stem + ".golden_output.txt");
  const Grid a = model->compute(input);
  EXPECT_LE((a - expected).cwiseAbs().maxCoeff(), terp_test::goldenAtol(stem));
  EXPECT_GT(a.maxCoeff() - a.minCoeff(), 1e-3f) << "the mask of " << stem << " is constant";
  EXPECT_NE(model->description().find(stem + ".pt"), std::string::npos);
  EXPECT_THROW(model->compute(Grid::Zero(20, 20)), std::invalid_argument);
}

TEST(TorchScriptAttention, FixtureMatchesThePythonGoldenPair) {
  REQUIRE_TORCH();
  expectGoldenPair(fixturePath("attention_fixture"));
}

TEST(TorchScriptAttention, ShippedModelMatchesItsGoldenPair) {
  REQUIRE_TORCH();
  expectGoldenPair(std::string(TERP_MODELS_DIR) + "/attention");
}

TEST(TorchScriptAttention, ShippedTiltSupervisedModelMatchesItsGoldenPair) {
  REQUIRE_TORCH();
  expectGoldenPair(std::string(TERP_MODELS_DIR) + "/attention_tilt");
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

}  // namespace
}  // namespace terp_costmap_layer
