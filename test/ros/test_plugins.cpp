// The plugin description XMLs (costmap_plugins.xml, blp_plugin.xml, exported in package.xml) name
// classes that pluginlib can load from the built libraries, as costmap_2d and move_base do.
#include <costmap_2d/layer.h>
#include <gtest/gtest.h>
#include <nav_core/base_global_planner.h>
#include <nav_core/base_local_planner.h>
#include <pluginlib/class_loader.hpp>

TEST(Plugins, CostmapLayerLoadsThroughPluginlib) {
  pluginlib::ClassLoader<costmap_2d::Layer> loader("costmap_2d", "costmap_2d::Layer");
  ASSERT_TRUE(loader.isClassAvailable("terp_costmap_layer::TerpCostmapLayer"));
  const auto layer = loader.createInstance("terp_costmap_layer::TerpCostmapLayer");
  EXPECT_TRUE(layer != nullptr);
}

TEST(Plugins, LocalPlannerLoadsThroughPluginlib) {
  pluginlib::ClassLoader<nav_core::BaseLocalPlanner> loader("nav_core",
                                                            "nav_core::BaseLocalPlanner");
  ASSERT_TRUE(loader.isClassAvailable("terp_local_planner/TerpLocalPlannerROS"));
  const auto planner = loader.createInstance("terp_local_planner/TerpLocalPlannerROS");
  EXPECT_TRUE(planner != nullptr);
}

TEST(Plugins, GlobalPlannerLoadsThroughPluginlib) {
  pluginlib::ClassLoader<nav_core::BaseGlobalPlanner> loader("nav_core",
                                                             "nav_core::BaseGlobalPlanner");
  ASSERT_TRUE(loader.isClassAvailable("terp_local_planner/TerpGlobalPlanner"));
  const auto planner = loader.createInstance("terp_local_planner/TerpGlobalPlanner");
  EXPECT_TRUE(planner != nullptr);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
