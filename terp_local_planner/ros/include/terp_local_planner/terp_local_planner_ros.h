// TerpLocalPlannerROS: the TERP local planner core as a nav_core::BaseLocalPlanner for move_base.
//
// setPlan() keeps the global plan; each computeVelocityCommands() hands it to the core in the
// costmap's global frame (LocalPlanner::setPlan, which the benchmark's route setting uses too),
// which takes as the goal g the plan's first point beyond the map it plans on (planLocalGoal), so
// that the waypoint is chosen on the exploration arc towards the plan's direction, or its final
// pose once that lies inside, and runs the waypoint selection and the velocity stage on the newest
// frame of the TERP layer named by `terrain_layer` (terp_common::TerrainFrameRegistry: its float
// cost, lethal cells, E and observed mask, as the benchmark plans on), with the lethal cells of
// the master grid (other layers' obstacles) added. Without a fresh frame (no such layer, or it
// has none newer than costmap_timeout) it plans on the master grid's values (fromCostmapValues,
// decoded with costmap_c_max) with the tilt checks off, and says so in ~status. A new plan to
// the same goal (move_base re-plans at planner_frequency) keeps the planner's progress history
// and remembered spots, so its back-off can act; a new goal clears them. It returns false, so that
// move_base starts its recovery behaviours, when the planner stops for lack of a safe waypoint or a
// feasible velocity; isGoalReached() compares the robot with the plan's final pose. Odometry (topic
// `odom`) gives the current velocity; a LaserScan (`scan_topic`, ScanObstacles) gives the velocity
// stage its obstacle frames. Parameters: the planner core's and PlannerRosParams'
// `velocity_policy`, `odom_timeout`, `costmap_timeout`, `costmap_c_max`, `terrain_layer`,
// `publish_markers` and the scan_* ones, under the planner's namespace; the core's are also served
// through dynamic_reconfigure. Each cycle's outcome goes to ~status (std_msgs/String: "<planner
// status>, waypoint <waypoint status>, obstacle frames <k>, tilt checks on|off (why)", e.g.
// "moving, waypoint arc, obstacle frames 10, tilt checks on"). Built only where nav_core is
// found.
#pragma once

#include <costmap_2d/costmap_2d_ros.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_core/base_local_planner.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <terp/TerpPlannerConfig.h>  // generated from cfg/TerpPlanner.cfg

#include "terp_common/reconfigure.h"
#include "terp_local_planner/planner_conversions.h"
#include "terp_local_planner/planner_factory.h"
#include "terp_local_planner/scan_obstacles.h"

namespace terp_local_planner {

class TerpLocalPlannerROS : public nav_core::BaseLocalPlanner {
 public:
  TerpLocalPlannerROS() = default;
  ~TerpLocalPlannerROS() override;
  void initialize(std::string name, tf2_ros::Buffer* tf,
                  costmap_2d::Costmap2DROS* costmap_ros) override;
  bool setPlan(const std::vector<geometry_msgs::PoseStamped>& plan) override;
  bool computeVelocityCommands(geometry_msgs::Twist& cmd_vel) override;
  bool isGoalReached() override;

 private:
  std::optional<RobotState> robotState();
  /// The kept global plan in the costmap's frame at the latest transform (call with
  /// planner_mutex_ held), or nullopt without a transform.
  std::optional<std::vector<Eigen::Vector2d>> planInCostmapFrame() const;
  /// The map to plan on now: the TERP layer's frame with the master grid's lethal cells (copied
  /// consistently: a rolling window moves its origin on the update thread), or the master grid;
  /// `tilt_off` says why the tilt checks are off ("" when they are on).
  PlannerMap currentMap(std::string& tilt_off);

  tf2_ros::Buffer* tf_ = nullptr;
  costmap_2d::Costmap2DROS* costmap_ros_ = nullptr;
  PlannerRosParams ros_params_;
  PlannerParams core_params_;
  std::mutex planner_mutex_;  // planner_ and core_params_: reconfiguration runs on another thread
  std::unique_ptr<LocalPlanner> planner_;
  std::unique_ptr<ScanObstacles> obstacles_;
  std::unique_ptr<terp_common::ParamsReconfigure<terp::TerpPlannerConfig, PlannerParams>>
      reconfigure_;
  ros::Subscriber odom_sub_;
  ros::Publisher marker_pub_;
  ros::Publisher status_pub_;  ///< ~status: "<planner status>, waypoint <waypoint status>"
  std::mutex odom_mutex_;
  std::optional<nav_msgs::Odometry> odom_;
  std::vector<geometry_msgs::PoseStamped> global_plan_;  // as move_base gave it (its own frame)
  CellMapping plan_mapping_;   // of the map the current waypoint was chosen on (markers)
  std::string terrain_layer_;  // the TERP layer's registry name ("" = none)
  long map_version_ = 0;
  bool initialized_ = false;
};

}  // namespace terp_local_planner
