// terp_planner_node: cost-map + odometry + goal in, cmd_vel out, without move_base.
// Subscribes terrain_frame (terp/TerrainFrame of terp_costmap_node: the float cost, lethal cells,
// E and observed mask the benchmark plans on; map_input terrain_frame, the default) or costmap
// (nav_msgs/OccupancyGrid, terp_costmap_node's encoding; map_input occupancy_grid: no E, the
// tilt checks off), odom
// (nav_msgs/Odometry), goal (geometry_msgs/PoseStamped, any frame with tf) and scan_topic
// (sensor_msgs/LaserScan: the velocity stage's obstacle frames, ScanObstacles); publishes cmd_vel
// (geometry_msgs/Twist) at control_rate, ~markers, ~cycle_ms and ~cycle_cpu_ms (std_msgs/Float32:
// the wall time and the thread's CPU time of each control cycle, for soak tests and profiling;
// terp_common/cycle_publisher.h) and /diagnostics. A stale cost-map or odometry,
// a frame mismatch or no goal commands zero velocity and says why (throttled log + diagnostics);
// a stale or missing laser leaves the stage with the cost-map only and says so. A map message in
// another frame than global_frame, older than costmap_timeout, or malformed (sizes, geometry,
// NaN or inf) is refused with its reason and counted; the last good one stays in use until it
// is stale.
// Parameters: the planner core's and PlannerRosParams (docs/parameters.md), all under ~.
#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <exception>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <terp/TerpPlannerConfig.h>  // generated from cfg/TerpPlanner.cfg

#include "terp_common/cycle_publisher.h"
#include "terp_common/reconfigure.h"
#include "terp_common/ros_params.h"
#include "terp_local_planner/planner_conversions.h"
#include "terp_local_planner/planner_factory.h"
#include "terp_local_planner/scan_obstacles.h"

namespace terp_local_planner {
namespace {

class PlannerNode {
 public:
  PlannerNode(ros::NodeHandle nh, ros::NodeHandle pnh) : pnh_(pnh), listener_(tf_) {
    using terp_common::fieldNames;
    std::set<std::string> known = fieldNames<PlannerParams>();
    for (const auto& n : fieldNames<PlannerRosParams>()) known.insert(n);
    known.insert("diagnostic_period");  // diagnostic_updater's own
    terp_common::rejectUnknownParams(pnh_, known);
    PlannerRosParams defaults;
    if (!pnh_.hasParam("velocity_policy")) defaults.velocity_policy = shippedPolicy();
    ros_params_ = terp_common::readParams<PlannerRosParams>(pnh_, defaults);
    core_params_ = terp_common::readParams<PlannerParams>(pnh_);
    planner_ = makeLocalPlanner(core_params_, ros_params_.velocity_policy);
    obstacles_ = std::make_unique<ScanObstacles>(nh, ros_params_, core_params_.velocity, tf_);
    reconfigure_ =
        std::make_unique<terp_common::ParamsReconfigure<terp::TerpPlannerConfig, PlannerParams>>(
            pnh_, core_params_, [this](const PlannerParams& next) {
              // A new planner (the policy reloaded for the new window); the goal carries over.
              planner_ = makeLocalPlanner(next, ros_params_.velocity_policy);
              obstacles_->configure(next.velocity);
              core_params_ = next;
              if (goal_) planner_->setGoal(*goal_);
              terp_common::publishInForce(pnh_, next);
            });
    cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
    cycles_ = terp_common::CyclePublisher(pnh_);
    if (ros_params_.publish_markers) {
      marker_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", 1);
    }
    if (ros_params_.map_input == kTerrainFrameInput) {
      costmap_sub_ = nh.subscribe("terrain_frame", 1, &PlannerNode::onTerrainFrame, this);
    } else {
      costmap_sub_ = nh.subscribe("costmap", 1, &PlannerNode::onCostmap, this);
    }
    odom_sub_ = nh.subscribe("odom", 1, &PlannerNode::onOdom, this);
    goal_sub_ = nh.subscribe("goal", 1, &PlannerNode::onGoal, this);
    diagnostics_.setHardwareID("terp_planner");
    diagnostics_.add("planner", this, &PlannerNode::diagnose);
    timer_ = pnh_.createTimer(ros::Duration(1.0 / ros_params_.control_rate), &PlannerNode::onTimer,
                              this);
    // What was loaded, for people and for the rostests (read-only: setting it changes nothing).
    pnh_.setParam("loaded_velocity_stage", planner_->velocityStage());
    terp_common::publishInForce(pnh_, ros_params_);
    terp_common::publishInForce(pnh_, core_params_);
    ROS_INFO(
        "terp_planner_node: velocity stage %s, costmap '%s', odom '%s', goal '%s', obstacles %s",
        planner_->velocityStage().c_str(), costmap_sub_.getTopic().c_str(),
        odom_sub_.getTopic().c_str(), goal_sub_.getTopic().c_str(),
        obstacles_->description().c_str());
  }

 private:
  /// Takes a map message stamped `header` that `build` converts, or refuses it with its reason.
  template <class Build>
  void receiveMap(const std_msgs::Header& header, Build&& build) {
    std::string refused;
    const double age = (ros::Time::now() - header.stamp).toSec();
    if (header.frame_id != ros_params_.global_frame) {
      ++maps_.wrong_frame;
      refused = "in '" + header.frame_id + "', expected '" + ros_params_.global_frame + "'";
    } else if (age > ros_params_.costmap_timeout) {
      ++maps_.stale;
      refused = "stamped " + std::to_string(age) + " s ago (costmap_timeout " +
                std::to_string(ros_params_.costmap_timeout) + " s)";
    } else {
      try {
        map_ = build();
        map_stamp_ = header.stamp;
        ++map_version_;
        ++maps_.used;
        return;
      } catch (const std::invalid_argument& e) {
        ++maps_.malformed;
        refused = e.what();
      }
    }
    last_refusal_ = refused;
    ROS_WARN_THROTTLE(2.0, "terp_planner_node: refused a map (%zu so far): %s", maps_.refused(),
                      refused.c_str());
  }
  void onTerrainFrame(const terp::TerrainFrameConstPtr& msg) {
    receiveMap(msg->header, [&] { return fromTerrainFrame(*msg); });
  }
  void onCostmap(const nav_msgs::OccupancyGridConstPtr& msg) {
    receiveMap(msg->header, [&] { return fromOccupancyGrid(*msg, ros_params_.costmap_c_max); });
  }
  void onOdom(const nav_msgs::OdometryConstPtr& msg) { odom_ = *msg; }
  void onGoal(const geometry_msgs::PoseStampedConstPtr& msg) {
    try {
      const auto goal = tf_.transform(*msg, ros_params_.global_frame, ros::Duration(0.2));
      goal_ = Eigen::Vector2d(goal.pose.position.x, goal.pose.position.y);
      planner_->setGoal(*goal_);
      goal_announced_ = false;
      ROS_INFO("terp_planner_node: new goal (%.2f, %.2f) in %s", goal.pose.position.x,
               goal.pose.position.y, ros_params_.global_frame.c_str());
    } catch (const tf2::TransformException& e) {
      ROS_WARN("terp_planner_node: ignored a goal in '%s': %s", msg->header.frame_id.c_str(),
               e.what());
    }
  }

  /// Why the robot must stop now, or "" when the inputs are fresh and consistent.
  std::string inputProblem(const ros::Time& now) const {
    if (!goal_) return "no goal";
    if (!map_) {
      return maps_.refused() == 0
                 ? "no cost-map received"
                 : "no good cost-map received (the last refused: " + last_refusal_ + ")";
    }
    const double map_age = (now - map_stamp_).toSec();
    if (map_age > ros_params_.costmap_timeout) {
      return "stale cost-map (" + std::to_string(map_age) + " s old)";
    }
    if (!odom_) return "no odometry received";
    if (odom_->header.frame_id != ros_params_.global_frame) {
      return "odometry in '" + odom_->header.frame_id + "', expected '" + ros_params_.global_frame +
             "'";
    }
    const double odom_age = (now - odom_->header.stamp).toSec();
    if (odom_age > ros_params_.odom_timeout) {
      return "stale odometry (" + std::to_string(odom_age) + " s old)";
    }
    return "";
  }

  void onTimer(const ros::TimerEvent&) {
    const terp_common::CycleTimer cycle;
    const ros::Time now = ros::Time::now();
    geometry_msgs::Twist cmd;  // zero unless the planner moves
    std::size_t work = 0;      // nothing computed while an input is missing or stale
    status_ = inputProblem(now);
    obstacle_problem_ = obstacles_->problem(now);
    if (status_.empty()) {
      if (!obstacle_problem_.empty()) {
        ROS_WARN_THROTTLE(10.0,
                          "terp_planner_node: no obstacle frames (%s): the velocity stage "
                          "sees the cost-map only",
                          obstacle_problem_.c_str());
      }
      const PlannerOutput out = planner_->computeVelocity(
          map_->view(), map_version_, stateFromOdometry(*odom_), obstacles_->frames(now));
      work = out.work();
      if (out.replanned) plan_mapping_ = map_->mapping;
      status_ = toString(out.status);
      if (!out.message.empty()) status_ += ": " + out.message;
      moving_ = drives(out.status);
      if (moving_) {
        if (out.status == PlannerStatus::kRecovering) {
          ROS_WARN_THROTTLE(2.0, "terp_planner_node: %s", status_.c_str());
        }
        cmd = safeTwist(out.v, out.omega, core_params_);
      } else if (out.status == PlannerStatus::kGoalReached) {
        if (!goal_announced_) ROS_INFO("terp_planner_node: goal reached");
        goal_announced_ = true;
      } else {
        ROS_WARN_THROTTLE(2.0, "terp_planner_node: stopped: %s", status_.c_str());
      }
      if (marker_pub_) {
        marker_pub_.publish(
            planMarkers(out, *planner_, plan_mapping_, ros_params_.global_frame, now));
      }
    } else {
      moving_ = false;
      if (status_ != "no goal")
        ROS_WARN_THROTTLE(2.0, "terp_planner_node: stopped: %s", status_.c_str());
    }
    cmd_pub_.publish(cmd);
    diagnostics_.update();
    cycles_.publish(cycle, work);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
    using diagnostic_msgs::DiagnosticStatus;
    const bool idle = status_ == "no goal" || status_ == toString(PlannerStatus::kGoalReached);
    stat.summary(moving_ || idle ? DiagnosticStatus::OK : DiagnosticStatus::WARN, status_);
    if (moving_ && !obstacle_problem_.empty()) {
      stat.mergeSummary(DiagnosticStatus::WARN, "no obstacle frames: " + obstacle_problem_);
    }
    stat.add("cost-map version", map_version_);
    stat.add("map input", ros_params_.map_input + " on '" + costmap_sub_.getTopic() + "'");
    stat.add("tilt checks", map_ && map_->hasElevation()
                                ? std::string("on")
                                : std::string("off: the map input has no elevation"));
    stat.add("maps used", maps_.used);
    stat.add("maps refused: wrong frame", maps_.wrong_frame);
    stat.add("maps refused: stale", maps_.stale);
    stat.add("maps refused: malformed", maps_.malformed);
    if (!last_refusal_.empty()) stat.add("last map refused", last_refusal_);
    stat.add("velocity stage", planner_->velocityStage());
    const auto scans = obstacles_->counters();
    stat.add("obstacle input", !obstacles_->enabled()      ? std::string("off")
                               : obstacle_problem_.empty() ? std::string("ok")
                                                           : obstacle_problem_);
    stat.add("scans used", scans.used);
    stat.add("scans without transform", scans.no_transform);
  }

  ros::NodeHandle pnh_;
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener listener_;
  PlannerRosParams ros_params_;
  PlannerParams core_params_;
  std::unique_ptr<LocalPlanner> planner_;
  std::unique_ptr<ScanObstacles> obstacles_;
  std::unique_ptr<terp_common::ParamsReconfigure<terp::TerpPlannerConfig, PlannerParams>>
      reconfigure_;
  ros::Publisher cmd_pub_, marker_pub_;
  terp_common::CyclePublisher cycles_;
  ros::Subscriber costmap_sub_, odom_sub_, goal_sub_;
  ros::Timer timer_;
  diagnostic_updater::Updater diagnostics_;
  std::optional<PlannerMap> map_;
  CellMapping plan_mapping_;
  ros::Time map_stamp_;
  long map_version_ = 0;
  struct MapCounters {
    std::size_t used = 0, wrong_frame = 0, stale = 0, malformed = 0;
    std::size_t refused() const { return wrong_frame + stale + malformed; }
  } maps_;
  std::string last_refusal_;  // why the last refused map was refused
  std::optional<nav_msgs::Odometry> odom_;
  std::optional<Eigen::Vector2d> goal_;
  bool goal_announced_ = false, moving_ = false;
  std::string status_ = "no goal";
  std::string obstacle_problem_;  // why there are no obstacle frames ("" when there are)
};

}  // namespace
}  // namespace terp_local_planner

int main(int argc, char** argv) {
  ros::init(argc, argv, "terp_planner_node");
  try {
    terp_local_planner::PlannerNode node{ros::NodeHandle(), ros::NodeHandle("~")};
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("terp_planner_node: %s", e.what());
    return 1;
  }
  return 0;
}
