#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "terp_costmap_layer/params.h"

namespace terp_costmap_layer {
namespace {

template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "";
}

TEST(Params, DefaultsAreValid) {
  EXPECT_NO_THROW(TerrainCostmapParams{}.validate());
  const TerrainCostmapParams p;
  EXPECT_EQ(p.elevation.grid_size, 40);  // paper: 40 x 40
  EXPECT_DOUBLE_EQ(p.elevation.resolution, 0.5);
  EXPECT_DOUBLE_EQ(p.cost.ground_clearance, 0.13);
  EXPECT_DOUBLE_EQ(p.cost.c_max, 80.0);
}

TEST(Params, FieldNamesAreUniqueAcrossComponents) {
  std::set<std::string> names;
  for (const auto& f : paramFields<TerrainCostmapParams>()) {
    EXPECT_TRUE(names.insert(f.name).second) << "duplicate parameter name " << f.name;
  }
  EXPECT_EQ(names.size(), 30u);  // memory_extent, the seven motion_* fields, max_face joined them
}

TEST(Params, TheMotionBandMustHaveAHeight) {
  ElevationMapParams p;
  p.motion_band_max = p.motion_band_min;
  EXPECT_THROW(p.validate(), ParameterError);
  p.motion_band_max = p.motion_band_min + 0.1;
  EXPECT_NO_THROW(p.validate());
}

TEST(Params, ApplySetsValuesByName) {
  TerrainCostmapParams p;
  applyParams(p, {{"grid_size", 80L},
                  {"resolution", 0.25},
                  {"ground_clearance", 0.2},
                  {"unknown_cells", std::string("no_information")},
                  {"attention_threads", 2.0}});
  EXPECT_EQ(p.elevation.grid_size, 80);
  EXPECT_DOUBLE_EQ(p.elevation.resolution, 0.25);
  EXPECT_DOUBLE_EQ(p.cost.ground_clearance, 0.2);
  EXPECT_EQ(p.cost.unknownCellPolicy(), UnknownCellPolicy::kNoInformation);
  EXPECT_EQ(p.attention.attention_threads, 2);
  EXPECT_NO_THROW(p.validate());
  const ParamMap back = toParamMap(p);
  EXPECT_EQ(std::get<long>(back.at("grid_size")), 80);
  EXPECT_EQ(std::get<std::string>(back.at("unknown_cells")), "no_information");
}

TEST(Params, UnknownKeyIsAnErrorNamingTheKey) {
  TerrainCostmapParams p;
  const std::string msg = errorOf([&] { applyParams(p, {{"ground_clarance", 0.1}}); });
  EXPECT_NE(msg.find("unknown parameter 'ground_clarance'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ground_clearance"), std::string::npos) << "lists the known names: " << msg;
}

TEST(Params, WrongTypeIsAnError) {
  TerrainCostmapParams p;
  EXPECT_NE(errorOf([&] {
              applyParams(p, {{"grid_size", 40.5}});
            }).find("'grid_size'"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              applyParams(p, {{"attention_model", 3.0}});
            }).find("a string"),
            std::string::npos);
}

TEST(Params, OutOfRangeValuesAreRejectedWithNameAndValue) {
  TerrainCostmapParams p;
  p.elevation.resolution = -0.5;
  const std::string msg = errorOf([&] { p.validate(); });
  EXPECT_NE(msg.find("'resolution' = -0.5"), std::string::npos) << msg;
  EXPECT_NE(msg.find("m/cell"), std::string::npos) << msg;

  TerrainCostmapParams nan_clearance;
  nan_clearance.cost.ground_clearance = std::nan("");
  EXPECT_NE(errorOf([&] { nan_clearance.validate(); }).find("'ground_clearance'"),
            std::string::npos);
}

TEST(Params, CrossFieldRulesAreChecked) {
  ElevationMapParams odd;
  odd.grid_size = 41;
  EXPECT_NE(errorOf([&] { odd.validate(); }).find("must be even"), std::string::npos);

  ElevationMapParams coarse_tree;
  coarse_tree.octree_resolution = 1.0;
  EXPECT_NE(errorOf([&] { coarse_tree.validate(); }).find("'octree_resolution'"),
            std::string::npos);

  ElevationMapParams forgetful;
  forgetful.keep_radius = 5.0;  // the 20 m grid needs ~14.8 m
  EXPECT_NE(errorOf([&] { forgetful.validate(); }).find("'keep_radius'"), std::string::npos);

  CostParams policy;
  policy.unknown_cells = "lethal";
  EXPECT_NE(errorOf([&] { policy.validate(); }).find("'unknown_cells'"), std::string::npos);
  CostParams form;
  form.cost_form = "product";
  EXPECT_NE(errorOf([&] { form.validate(); }).find("'cost_form'"), std::string::npos);

  AttentionParams empty_model;
  empty_model.attention_model = "";
  EXPECT_NE(errorOf([&] { empty_model.validate(); }).find("'attention_model'"), std::string::npos);
}

}  // namespace
}  // namespace terp_costmap_layer
