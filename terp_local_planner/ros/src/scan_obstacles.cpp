#include "terp_local_planner/scan_obstacles.h"

#include <tf2_eigen/tf2_eigen.h>

#include <sstream>

namespace terp_local_planner {

std::vector<Eigen::Vector2d> laserScanPoints(const sensor_msgs::LaserScan& scan,
                                             const Eigen::Isometry3d& to_planning,
                                             double max_range) {
  PlanarScan beams;
  beams.angle_min = scan.angle_min;
  beams.angle_increment = scan.angle_increment;
  beams.range_min = scan.range_min;
  beams.range_max = scan.range_max;
  return planarScanPoints(beams, scan.ranges, to_planning, max_range);
}

ScanObstacles::ScanObstacles(ros::NodeHandle nh, const PlannerRosParams& params,
                             const VelocityParams& velocity, tf2_ros::Buffer& tf)
    : params_(params),
      tf_(tf),
      buffer_(velocity.obstacle_frames, velocity.frame_period, params.scan_timeout) {
  if (enabled()) sub_ = nh.subscribe(params_.scan_topic, 5, &ScanObstacles::onScan, this);
}

void ScanObstacles::configure(const VelocityParams& velocity) {
  std::lock_guard<std::mutex> lock(mutex_);
  buffer_ =
      ObstacleFrameBuffer(velocity.obstacle_frames, velocity.frame_period, params_.scan_timeout);
}

void ScanObstacles::onScan(const sensor_msgs::LaserScanConstPtr& msg) {
  Eigen::Isometry3d to_planning;
  try {
    to_planning = tf2::transformToEigen(tf_.lookupTransform(params_.global_frame,
                                                            msg->header.frame_id, msg->header.stamp,
                                                            ros::Duration(params_.tf_timeout)));
  } catch (const tf2::TransformException& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++counters_.no_transform;
    ROS_WARN_THROTTLE(2.0, "terp planner: dropped a scan without a transform (%zu so far): %s",
                      counters_.no_transform, e.what());
    return;
  }
  const auto points = laserScanPoints(*msg, to_planning, params_.scan_range);
  std::lock_guard<std::mutex> lock(mutex_);
  if (buffer_.add(msg->header.stamp.toSec(), points)) {
    ++counters_.used;
  } else {
    ++counters_.refused;
    ROS_WARN_THROTTLE(2.0, "terp planner: dropped a scan older than the newest (%zu so far)",
                      counters_.refused);
  }
}

std::vector<std::vector<Eigen::Vector2d>> ScanObstacles::frames(const ros::Time& now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return buffer_.frames(now.toSec());
}

std::string ScanObstacles::problem(const ros::Time& now) const {
  if (!enabled()) return "";
  std::lock_guard<std::mutex> lock(mutex_);
  if (!buffer_.stale(now.toSec())) return "";
  const double newest = buffer_.newestStamp();
  std::ostringstream s;
  if (std::isnan(newest)) {
    s << "no laser scan on '" << sub_.getTopic() << "'";
    if (counters_.no_transform > 0) {
      s << " with a transform into '" << params_.global_frame << "' (" << counters_.no_transform
        << " dropped)";
    }
  } else {
    s << "the newest laser scan is " << now.toSec() - newest << " s old";
  }
  return s.str();
}

std::string ScanObstacles::description() const {
  return enabled() ? "'" + sub_.getTopic() + "'" : "off (scan_topic '')";
}

ScanObstacles::Counters ScanObstacles::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

}  // namespace terp_local_planner
