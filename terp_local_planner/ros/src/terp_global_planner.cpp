#include "terp_local_planner/terp_global_planner.h"

#include <nav_msgs/Path.h>
#include <std_msgs/String.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <pluginlib/class_list_macros.hpp>

#include <cmath>

#include "terp_common/ros_params.h"
#include "terp_common/terrain_frame_registry.h"
#include "terp_local_planner/planner_ros_params.h"

PLUGINLIB_EXPORT_CLASS(terp_local_planner::TerpGlobalPlanner, nav_core::BaseGlobalPlanner)

namespace terp_local_planner {

void TerpGlobalPlanner::initialize(std::string name, costmap_2d::Costmap2DROS* costmap_ros) {
  if (initialized_) {
    ROS_WARN("%s: initialize() called twice; ignored", name.c_str());
    return;
  }
  name_ = name;
  costmap_ros_ = costmap_ros;
  ros::NodeHandle pnh("~/" + name);
  terp_common::rejectUnknownParams(pnh, terp_common::fieldNames<GlobalPlannerRosParams>());
  GlobalPlannerRosParams defaults;
  defaults.terrain_layer = costmap_ros->getName() + "/terp_terrain";
  const auto ros_params = terp_common::readParams<GlobalPlannerRosParams>(pnh, defaults);
  memory_name_ = terp_common::inPrivateNamespace(ros_params.terrain_layer);
  // The core's keys where the local planner reads them: one set for the route and the waypoints.
  const std::string& from = ros_params.planner_namespace;
  params_ = terp_common::readParams<PlannerParams>(
      from.empty() ? pnh : ros::NodeHandle(terp_common::inPrivateNamespace(from)));
  tracker_ = std::make_unique<RouteTracker>(params_);
  plan_pub_ = pnh.advertise<nav_msgs::Path>("plan", 1);
  status_pub_ = pnh.advertise<std_msgs::String>("status", 1);
  initialized_ = true;
  ROS_INFO("%s: TERP route over the memory of '%s' (costmap '%s'), route_period %.2f s",
           name.c_str(), memory_name_.c_str(), costmap_ros->getName().c_str(),
           params_.route.route_period);
}

bool TerpGlobalPlanner::fail(const std::string& why) {
  ROS_WARN_THROTTLE(2.0, "%s: no route: %s", name_.c_str(), why.c_str());
  std_msgs::String status;
  status.data = "no route: " + why;
  status_pub_.publish(status);
  return false;
}

bool TerpGlobalPlanner::makePlan(const geometry_msgs::PoseStamped& start,
                                 const geometry_msgs::PoseStamped& goal,
                                 std::vector<geometry_msgs::PoseStamped>& plan) {
  plan.clear();
  if (!initialized_) {
    ROS_ERROR("TerpGlobalPlanner: makePlan() before initialize()");
    return false;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string& frame = costmap_ros_->getGlobalFrameID();
  if (goal.header.frame_id != frame || start.header.frame_id != frame) {
    return fail("the start and the goal must be in the costmap's frame '" + frame + "', got '" +
                start.header.frame_id + "' and '" + goal.header.frame_id + "'");
  }
  const Eigen::Vector2d robot(start.pose.position.x, start.pose.position.y);
  const Eigen::Vector2d to(goal.pose.position.x, goal.pose.position.y);
  if (!robot.allFinite() || !to.allFinite()) return fail("the start or the goal is not finite");
  if (!terp_common::TerrainMemoryRegistry::lent(memory_name_)) {
    return fail("no TERP memory under '" + memory_name_ +
                "': the global costmap needs the TERP layer with mode: memory (terrain_layer)");
  }
  const auto window =
      terp_common::TerrainMemoryRegistry::window(memory_name_, routeBox(robot, to, params_.route));
  if (!window || window->rows() == 0 || window->cols() == 0) {
    return fail("the memory holds no ground around the robot and the goal yet");
  }
  CostMapView view{&window->cost, &window->lethal, window->mapping};
  view.elevation = &window->elevation;  // the tilt edge cost, as the benchmark's TERP plans
  view.observed = &window->observed;
  const std::vector<Eigen::Vector2d>& points =
      tracker_->update(view, robot, to, ros::Time::now().toSec());
  const Route& route = tracker_->last();
  if (points.empty()) return fail(route.message.empty() ? "no route" : route.message);
  // Poses along the route, each facing the next point; the goal keeps its own orientation.
  const ros::Time now = ros::Time::now();
  for (std::size_t i = 0; i < points.size(); ++i) {
    geometry_msgs::PoseStamped p;
    p.header.frame_id = frame;
    p.header.stamp = now;
    p.pose.position.x = points[i].x();
    p.pose.position.y = points[i].y();
    if (i + 1 < points.size()) {
      const Eigen::Vector2d d = points[i + 1] - points[i];
      tf2::Quaternion q;
      q.setRPY(0, 0, std::atan2(d.y(), d.x()));
      p.pose.orientation = tf2::toMsg(q);
    } else {
      p.pose.orientation = goal.pose.orientation;
    }
    plan.push_back(p);
  }
  if (tracker_->planned()) {
    nav_msgs::Path path;
    path.header.frame_id = frame;
    path.header.stamp = now;
    path.poses = plan;
    plan_pub_.publish(path);
  }
  std_msgs::String status;
  status.data = std::string(tracker_->planned() ? "planned" : "kept") + ", " +
                (route.reaches_goal ? "reaches the goal" : "stops short: " + route.message) +
                ", cost " + std::to_string(route.cost) + ", routes " +
                std::to_string(tracker_->routes());
  status_pub_.publish(status);
  return true;
}

}  // namespace terp_local_planner
