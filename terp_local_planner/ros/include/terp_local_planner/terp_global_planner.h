// TerpGlobalPlanner: the benchmark's route as a nav_core::BaseGlobalPlanner for move_base, so that
// a robot follows the route the route setting measured, not another planner's.
//
// Each makePlan() asks the TERP layer named by `terrain_layer` (a layer of the global costmap in
// `mode: memory`) for its memory of the ground seen, in the box of the robot and the goal grown
// by route_margin (routeBox(); terp_common::TerrainMemoryRegistry: the memory's float cost,
// lethal cells, E and observed mask, not the master grid's bytes), and hands it to the core's
// RouteTracker, as the benchmark's RouteFollower does: the route is planned again every
// route_period, at once for a new goal, and when the ground ahead on it turns blocked; between
// those the route kept is returned. So move_base's planner_frequency only says how often that is
// checked (the shipped config: 10 Hz, the benchmark's control rate). What it returns is
// routeToFollow(): the route, then the goal where the ground seen does not reach it. The planner
// core's keys (inflation_radius, the tilt limits, unknown_cost, route_*) are read from
// `planner_namespace` (default: the local planner's, TerpLocalPlannerROS), so the route and the
// local planner share one set. Each plan goes to ~plan (nav_msgs/Path) and its outcome to ~status
// (std_msgs/String). Built only where nav_core is found.
#pragma once

#include <costmap_2d/costmap_2d_ros.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_core/base_global_planner.h>
#include <ros/ros.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "terp_local_planner/params.h"
#include "terp_local_planner/route.h"

namespace terp_local_planner {

class TerpGlobalPlanner : public nav_core::BaseGlobalPlanner {
 public:
  TerpGlobalPlanner() = default;
  void initialize(std::string name, costmap_2d::Costmap2DROS* costmap_ros) override;
  bool makePlan(const geometry_msgs::PoseStamped& start, const geometry_msgs::PoseStamped& goal,
                std::vector<geometry_msgs::PoseStamped>& plan) override;

 private:
  bool fail(const std::string& why);

  costmap_2d::Costmap2DROS* costmap_ros_ = nullptr;
  std::string name_;
  std::string memory_name_;  ///< the layer's registry name (its namespace)
  PlannerParams params_;
  std::unique_ptr<RouteTracker> tracker_;
  ros::Publisher plan_pub_, status_pub_;
  std::mutex mutex_;
  bool initialized_ = false;
};

}  // namespace terp_local_planner
