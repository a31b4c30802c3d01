#include "terp_local_planner/terp_local_planner_ros.h"

#include <std_msgs/String.h>
#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <pluginlib/class_list_macros.hpp>

#include <cstdint>
#include <set>
#include <stdexcept>
#include <vector>

#include "terp_common/ros_params.h"
#include "terp_common/terrain_frame_registry.h"

PLUGINLIB_EXPORT_CLASS(terp_local_planner::TerpLocalPlannerROS, nav_core::BaseLocalPlanner)

namespace terp_local_planner {

namespace {
// A new local goal closer than this to the kept one is not a new goal (setGoal re-plans).
}  // namespace

void TerpLocalPlannerROS::initialize(std::string name, tf2_ros::Buffer* tf,
                                     costmap_2d::Costmap2DROS* costmap_ros) {
  if (initialized_) {
    ROS_WARN("%s: initialize() called twice; ignored", name.c_str());
    return;
  }
  tf_ = tf;
  costmap_ros_ = costmap_ros;
  ros::NodeHandle pnh("~/" + name);
  std::set<std::string> known = terp_common::fieldNames<PlannerParams>();
  known.insert({"velocity_policy", "odom_timeout", "publish_markers", "odom_topic", "scan_topic",
                "scan_range", "scan_timeout", "tf_timeout", "costmap_c_max", "costmap_timeout",
                "terrain_layer"});
  terp_common::rejectUnknownParams(pnh, known);
  PlannerRosParams defaults;
  defaults.global_frame = costmap_ros_->getGlobalFrameID();
  if (!pnh.hasParam("velocity_policy")) defaults.velocity_policy = shippedPolicy();
  ros_params_ = terp_common::readParams<PlannerRosParams>(pnh, defaults);
  core_params_ = terp_common::readParams<PlannerParams>(pnh);
  planner_ = makeLocalPlanner(core_params_, ros_params_.velocity_policy);
  terrain_layer_ = terp_common::inPrivateNamespace(ros_params_.terrain_layer);
  obstacles_ =
      std::make_unique<ScanObstacles>(ros::NodeHandle(), ros_params_, core_params_.velocity, *tf_);
  reconfigure_ =
      std::make_unique<terp_common::ParamsReconfigure<terp::TerpPlannerConfig, PlannerParams>>(
          pnh, core_params_, [this, pnh](const PlannerParams& next) {
            auto planner = makeLocalPlanner(next, ros_params_.velocity_policy);
            std::lock_guard<std::mutex> lock(planner_mutex_);
            planner_ = std::move(planner);
            obstacles_->configure(next.velocity);
            core_params_ = next;
            terp_common::publishInForce(pnh, next);
          });
  std::string odom_topic;
  pnh.param<std::string>("odom_topic", odom_topic, "odom");
  odom_sub_ = ros::NodeHandle().subscribe<nav_msgs::Odometry>(
      odom_topic, 1, [this](const nav_msgs::OdometryConstPtr& msg) {
        std::lock_guard<std::mutex> lock(odom_mutex_);
        odom_ = *msg;
      });
  if (ros_params_.publish_markers) {
    marker_pub_ = pnh.advertise<visualization_msgs::MarkerArray>("markers", 1);
  }
  status_pub_ = pnh.advertise<std_msgs::String>("status", 1);
  initialized_ = true;
  // What was loaded, for people and for the rostests (read-only: setting it changes nothing).
  pnh.setParam("loaded_velocity_stage", planner_->velocityStage());
  terp_common::publishInForce(pnh, ros_params_);
  terp_common::publishInForce(pnh, core_params_);
  ROS_INFO("%s: TERP local planner (velocity stage %s) on costmap '%s', obstacles %s", name.c_str(),
           planner_->velocityStage().c_str(), costmap_ros_->getName().c_str(),
           obstacles_->description().c_str());
}

bool TerpLocalPlannerROS::setPlan(const std::vector<geometry_msgs::PoseStamped>& plan) {
  if (!initialized_) {
    ROS_ERROR("TerpLocalPlannerROS: setPlan() before initialize()");
    return false;
  }
  std::lock_guard<std::mutex> lock(planner_mutex_);
  global_plan_ = plan;
  // Each cycle hands the core the plan in the costmap's frame (LocalPlanner::setPlan): a plan to
  // the same goal keeps the progress history and remembered spots the back-off needs.
  if (plan.empty()) {
    planner_->clearGoal();
    return false;
  }
  return true;
}

std::optional<std::vector<Eigen::Vector2d>> TerpLocalPlannerROS::planInCostmapFrame() const {
  // Brought into the costmap's frame on every cycle, at the latest transform, so that
  // localisation corrections (map -> odom) reach the plan.
  const std::string& frame = costmap_ros_->getGlobalFrameID();
  std::vector<Eigen::Vector2d> points;
  points.reserve(global_plan_.size());
  try {
    geometry_msgs::TransformStamped t;
    const std::string& from = global_plan_.front().header.frame_id;
    if (from != frame) t = tf_->lookupTransform(frame, from, ros::Time(0), ros::Duration(0.1));
    for (const auto& pose : global_plan_) {
      geometry_msgs::PoseStamped p = pose;
      if (from != frame) tf2::doTransform(pose, p, t);
      points.emplace_back(p.pose.position.x, p.pose.position.y);
    }
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(2.0, "TerpLocalPlannerROS: cannot bring the plan into '%s': %s",
                      frame.c_str(), e.what());
    return std::nullopt;
  }
  return points;
}

std::optional<RobotState> TerpLocalPlannerROS::robotState() {
  geometry_msgs::PoseStamped pose;
  if (!costmap_ros_->getRobotPose(pose)) return std::nullopt;
  RobotState s;
  s.x = pose.pose.position.x;
  s.y = pose.pose.position.y;
  s.yaw = tf2::getYaw(pose.pose.orientation);
  std::lock_guard<std::mutex> lock(odom_mutex_);
  if (odom_ && (ros::Time::now() - odom_->header.stamp).toSec() <= ros_params_.odom_timeout) {
    s.v = odom_->twist.twist.linear.x;
    s.omega = odom_->twist.twist.angular.z;
  } else {
    ROS_WARN_THROTTLE(5.0,
                      "TerpLocalPlannerROS: no fresh odometry; the dynamic window is "
                      "centred on zero velocity");
  }
  return s;
}

bool TerpLocalPlannerROS::computeVelocityCommands(geometry_msgs::Twist& cmd_vel) {
  cmd_vel = geometry_msgs::Twist();
  if (!initialized_) return false;
  const auto state = robotState();
  if (!state) {
    ROS_WARN_THROTTLE(2.0, "TerpLocalPlannerROS: no robot pose: stopping");
    return false;
  }
  std::string tilt_off;
  const PlannerMap map = currentMap(tilt_off);
  if (!tilt_off.empty()) {
    ROS_WARN_THROTTLE(10.0, "TerpLocalPlannerROS: the tilt checks are off: %s", tilt_off.c_str());
  }
  std::lock_guard<std::mutex> lock(planner_mutex_);
  if (global_plan_.empty()) return false;
  const auto plan = planInCostmapFrame();
  if (!plan) return false;
  planner_->setPlan(*plan);
  const ros::Time now = ros::Time::now();
  const auto frames = obstacles_->frames(now);
  const std::string obstacle_problem = obstacles_->problem(now);
  if (!obstacle_problem.empty()) {
    ROS_WARN_THROTTLE(10.0,
                      "TerpLocalPlannerROS: no obstacle frames (%s): the velocity stage "
                      "sees the costmap only",
                      obstacle_problem.c_str());
  }
  PlannerOutput out = planner_->computeVelocity(map.view(), ++map_version_, *state, frames);
  if (out.replanned) plan_mapping_ = map.mapping;
  std_msgs::String status;
  status.data = std::string(toString(out.status)) + ", waypoint " + toString(out.waypoint.status) +
                ", obstacle frames " + std::to_string(frames.size()) +
                (tilt_off.empty() ? ", tilt checks on" : ", tilt checks off (" + tilt_off + ")");
  status_pub_.publish(status);
  if (marker_pub_) {
    marker_pub_.publish(planMarkers(out, *planner_, plan_mapping_, costmap_ros_->getGlobalFrameID(),
                                    ros::Time::now()));
  }
  switch (out.status) {
    case PlannerStatus::kRecovering:
      ROS_WARN_THROTTLE(2.0, "TerpLocalPlannerROS: %s", out.message.c_str());
      [[fallthrough]];
    case PlannerStatus::kMoving:
      cmd_vel = safeTwist(out.v, out.omega, core_params_);
      return true;
    case PlannerStatus::kGoalReached:
      return true;  // zero; isGoalReached() decides about the plan's end
    default:
      ROS_WARN_THROTTLE(2.0, "TerpLocalPlannerROS: %s%s%s", toString(out.status),
                        out.message.empty() ? "" : ": ", out.message.c_str());
      return false;
  }
}

PlannerMap TerpLocalPlannerROS::currentMap(std::string& tilt_off) {
  costmap_2d::Costmap2D* costmap = costmap_ros_->getCostmap();
  std::vector<std::uint8_t> values;
  int sx = 0, sy = 0;
  double ox = 0, oy = 0, res = 0;
  {
    // One consistent copy: the costmap's update thread may move a rolling window's origin.
    std::unique_lock<costmap_2d::Costmap2D::mutex_t> lock(*costmap->getMutex());
    sx = static_cast<int>(costmap->getSizeInCellsX());
    sy = static_cast<int>(costmap->getSizeInCellsY());
    ox = costmap->getOriginX(), oy = costmap->getOriginY(), res = costmap->getResolution();
    values.assign(costmap->getCharMap(), costmap->getCharMap() + static_cast<std::size_t>(sx) * sy);
  }
  const terp::TerrainFrameConstPtr frame =
      terrain_layer_.empty() ? nullptr : terp_common::TerrainFrameRegistry::latest(terrain_layer_);
  if (terrain_layer_.empty()) {
    tilt_off = "terrain_layer is ''";
  } else if (!frame) {
    tilt_off = "no frame from the layer '" + terrain_layer_ + "'";
  } else if (frame->header.frame_id != costmap_ros_->getGlobalFrameID()) {
    tilt_off = "the layer's frame is in '" + frame->header.frame_id + "'";
  } else if ((ros::Time::now() - frame->header.stamp).toSec() > ros_params_.costmap_timeout) {
    tilt_off = "the layer's newest frame is older than costmap_timeout";
  } else {
    try {
      PlannerMap map = fromTerrainFrame(*frame);
      addLethalCells(map, values.data(), sx, sy, ox, oy, res);
      tilt_off.clear();
      return map;
    } catch (const std::invalid_argument& e) {
      tilt_off = e.what();
    }
  }
  return fromCostmapValues(values.data(), sx, sy, ox, oy, res, ros_params_.costmap_c_max);
}

bool TerpLocalPlannerROS::isGoalReached() {
  if (!initialized_) return false;
  const auto state = robotState();
  std::lock_guard<std::mutex> lock(planner_mutex_);
  if (!state || global_plan_.empty()) return false;
  const auto plan = planInCostmapFrame();
  return plan && (Eigen::Vector2d(state->x, state->y) - plan->back()).norm() <=
                     core_params_.planner.goal_tolerance;
}

TerpLocalPlannerROS::~TerpLocalPlannerROS() {
  // No callback may run into members being destroyed.
  odom_sub_.shutdown();
  obstacles_.reset();
  reconfigure_.reset();
}

}  // namespace terp_local_planner
