// The velocity stage's obstacle frames on ROS: a sensor_msgs/LaserScan topic brought into the
// planning frame and kept, one frame per frame_period, by the core's ObstacleFrameBuffer. Shared by
// terp_planner_node and the nav_core plugin.
#pragma once

#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>

#include <Eigen/Geometry>
#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

#include "terp_local_planner/laser_scan.h"
#include "terp_local_planner/obstacle_frame_buffer.h"
#include "terp_local_planner/params.h"
#include "terp_local_planner/planner_ros_params.h"

namespace terp_local_planner {

/// The hits of a scan in the planning frame: the core's planarScanPoints() of its fields.
std::vector<Eigen::Vector2d> laserScanPoints(const sensor_msgs::LaserScan& scan,
                                             const Eigen::Isometry3d& to_planning,
                                             double max_range);

/// Subscribes `scan_topic` (unless it is ""), transforms each scan with tf2 at its own stamp into
/// global_frame and offers its points to an ObstacleFrameBuffer of the velocity stage's
/// obstacle_frames at its frame_period, with scan_timeout as the age limit: a stale laser gives no
/// frames (the stage then sees the cost-map only) rather than frozen obstacles. Thread-safe: the
/// plugin's scan callbacks run beside move_base's controller thread.
class ScanObstacles {
 public:
  ScanObstacles(ros::NodeHandle nh, const PlannerRosParams& params, const VelocityParams& velocity,
                tf2_ros::Buffer& tf);
  /// A new frame count or period (dynamic_reconfigure): the history starts again.
  void configure(const VelocityParams& velocity);

  bool enabled() const { return !params_.scan_topic.empty(); }
  /// The frames at `now`, newest first; empty when disabled or stale.
  std::vector<std::vector<Eigen::Vector2d>> frames(const ros::Time& now) const;
  /// Why frames(now) is empty ("" when it is not, or when the input is disabled).
  std::string problem(const ros::Time& now) const;
  /// For start-up logs: the resolved topic in quotes, or "off (scan_topic '')".
  std::string description() const;

  struct Counters {
    std::size_t used = 0;          ///< scans offered to the buffer
    std::size_t no_transform = 0;  ///< dropped: no transform into global_frame in time
    std::size_t refused = 0;       ///< dropped: older than the newest frame
  };
  Counters counters() const;

 private:
  void onScan(const sensor_msgs::LaserScanConstPtr& msg);

  PlannerRosParams params_;
  tf2_ros::Buffer& tf_;
  mutable std::mutex mutex_;  // buffer_, counters_
  ObstacleFrameBuffer buffer_;
  Counters counters_;
  ros::Subscriber sub_;
};

}  // namespace terp_local_planner
