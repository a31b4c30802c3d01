// The cost-map core's ROS side, shared by terp_costmap_node and the costmap_2d layer: parameters
// from the server, PointCloud2 -> world points through tf2, and a frame at the robot's pose.
// Message conversion and the rules for bad input live here once; the core knows no ROS.
#pragma once

#include <geometry_msgs/Transform.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include <terp/TerpCostmapConfig.h>  // generated from cfg/TerpCostmap.cfg
#include <terp/TerrainFrame.h>       // generated from msg/TerrainFrame.msg

#include "terp_common/param_fields.h"
#include "terp_common/reconfigure.h"
#include "terp_costmap_layer/costmap_ros_params.h"
#include "terp_costmap_layer/terrain_costmap.h"

namespace terp_costmap_layer {

/// "" when `cloud` has float32 x, y and z fields and data for width x height points, else why not.
std::string checkCloudLayout(const sensor_msgs::PointCloud2& cloud);

/// The points of a cloud that passed checkCloudLayout(), in the cloud's own frame, N x 3.
/// Non-finite points stay non-finite: the core drops and counts them.
PointMatrix cloudPoints(const sensor_msgs::PointCloud2& cloud);

/// The planar pose (x, y, z and yaw) of a transform.
RobotPose poseFromTransform(const geometry_msgs::Transform& t);

/// costmap_2d value -> OccupancyGrid value: 255 -> -1 (unknown), 253..254 -> 100 (lethal),
/// 0..252 -> 0..99 (linear, rounded).
std::int8_t occupancyFromCostmapValue(std::uint8_t value);

/// A world-aligned window as an OccupancyGrid in `frame` (row iy, column ix = data[iy * w + ix]).
nav_msgs::OccupancyGrid toOccupancyGrid(const WorldCostWindow& window, const std::string& frame,
                                        const ros::Time& stamp);

/// What the planner plans on from `frame`: its scaled cost, lethal cells, E and observed mask at
/// the pose it was computed at, in `world_frame`, stamped `stamp` (msg/TerrainFrame.msg).
terp::TerrainFrame toTerrainFrameMsg(const TerrainFrame& frame, const std::string& world_frame,
                                     const ros::Time& stamp);

/// A heading-aligned grid as a 32FC1 image (row 0 = farthest ahead, column 0 = farthest left).
sensor_msgs::Image toImage(const Grid& grid, const std::string& frame, const ros::Time& stamp);

/// Counts of what happened to the clouds received so far.
struct CloudCounters {
  std::size_t used = 0;            ///< inserted into the elevation map
  std::size_t malformed = 0;       ///< dropped: wrong fields or size
  std::size_t no_transform = 0;    ///< dropped: no transform to global_frame in time
  std::size_t bad_pose = 0;        ///< dropped: a robot pose the map cannot hold (see the core)
  std::size_t points_dropped = 0;  ///< non-finite points the core dropped from used clouds
};

/// Call order: construct (subscribes the cloud topic), then update() whenever a cost-map is
/// wanted. Cloud callbacks and update() may run on different threads.
class TerrainCostmapROS {
 public:
  /// Reads TerrainCostmapParams and CostmapRosParams from `nh` (a private namespace), loads the
  /// attention model (default: the core's, uniform) and serves the core's parameters through
  /// dynamic_reconfigure (a change rebuilds the core: the elevation map starts afresh). Throws
  /// ParameterError (a bad or unknown parameter) or ModelLoadError (the model's path) so that the
  /// caller fails at start-up. `extra_params`: other names the caller reads from the same
  /// namespace.
  TerrainCostmapROS(ros::NodeHandle nh, tf2_ros::Buffer& tf,
                    const std::set<std::string>& extra_params = {});
  ~TerrainCostmapROS();
  TerrainCostmapROS(const TerrainCostmapROS&) = delete;
  TerrainCostmapROS& operator=(const TerrainCostmapROS&) = delete;

  /// A frame at the robot's current pose, or nullopt with the reason in `why` (no cloud yet, the
  /// last one older than cloud_timeout, or no robot transform).
  std::optional<TerrainFrame> update(std::string& why);

  /// The core's memory of the ground seen (TerrainMemory) over `box` [m, global_frame], or
  /// nullopt without memory (memory_extent 0).
  std::optional<MemoryWindow> memoryWindow(const Eigen::AlignedBox2d& box) const;

  const CostmapRosParams& rosParams() const { return ros_params_; }
  /// The core's parameters in force (a copy: dynamic_reconfigure may change them).
  TerrainCostmapParams coreParams() const;
  CloudCounters counters() const;
  /// Stamp of the newest cloud inserted (zero before the first).
  ros::Time lastCloudStamp() const;
  void reset();
  /// `f` runs on the cloud callback's thread after each cloud is inserted (none before: the
  /// standalone node's update_rate 0 computes a cost-map per cloud with it).
  void setOnCloudInserted(std::function<void()> f) { on_inserted_ = std::move(f); }

 private:
  void onCloud(const sensor_msgs::PointCloud2ConstPtr& msg);
  /// Inserts a cloud into the core (mutex_ held); false when the core refused its pose.
  bool insert(const PointMatrix& points_sensor, const geometry_msgs::TransformStamped& robot,
              const geometry_msgs::TransformStamped& sensor, const ros::Time& stamp);

  ros::NodeHandle nh_;
  tf2_ros::Buffer& tf_;
  CostmapRosParams ros_params_;
  TerrainCostmapParams core_params_;
  std::unique_ptr<TerrainCostmap> core_;
  ros::Subscriber cloud_sub_;
  ros::Publisher normalized_pub_, attention_pub_, cost_pub_;
  mutable std::mutex mutex_;  // guards core_, core_params_, counters_, last_cloud_
  CloudCounters counters_;
  ros::Time last_cloud_;
  std::function<void()> on_inserted_;
  std::unique_ptr<terp_common::ParamsReconfigure<terp::TerpCostmapConfig, TerrainCostmapParams>>
      reconfigure_;
};

}  // namespace terp_costmap_layer
