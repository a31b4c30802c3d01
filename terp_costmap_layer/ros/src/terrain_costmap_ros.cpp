#include "terp_costmap_layer/terrain_costmap_ros.h"

#include <sensor_msgs/PointField.h>
#include <tf2/utils.h>
#include <tf2_eigen/tf2_eigen.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "terp_common/ros_params.h"

namespace terp_costmap_layer {

namespace {
constexpr const char* kXyz[3] = {"x", "y", "z"};

/// The cloud's field called `name` (the last one, if repeated), or null.
const sensor_msgs::PointField* findField(const sensor_msgs::PointCloud2& cloud, const char* name) {
  const sensor_msgs::PointField* field = nullptr;
  for (const auto& f : cloud.fields) {
    if (f.name == name) field = &f;
  }
  return field;
}
}  // namespace

std::string checkCloudLayout(const sensor_msgs::PointCloud2& cloud) {
  if (cloud.is_bigendian) return "big-endian data is not supported";
  std::uint64_t end = 0;  // 64 bits: a corrupt offset must not wrap around
  for (const char* name : kXyz) {
    const sensor_msgs::PointField* field = findField(cloud, name);
    if (!field) return std::string("no '") + name + "' field";
    if (field->datatype != sensor_msgs::PointField::FLOAT32 || field->count < 1) {
      return std::string("field '") + name + "' is not float32";
    }
    end = std::max<std::uint64_t>(end, static_cast<std::uint64_t>(field->offset) + 4u);
  }
  if (cloud.point_step < end) return "point_step is smaller than the x, y, z fields";
  if (cloud.row_step < static_cast<std::uint64_t>(cloud.width) * cloud.point_step) {
    return "row_step is smaller than width x point_step";
  }
  if (cloud.data.size() < static_cast<std::uint64_t>(cloud.row_step) * cloud.height) {
    return "data holds " + std::to_string(cloud.data.size()) +
           " bytes, less than row_step x height";
  }
  return "";
}

PointMatrix cloudPoints(const sensor_msgs::PointCloud2& cloud) {
  std::uint32_t offset[3];
  for (int k = 0; k < 3; ++k) offset[k] = findField(cloud, kXyz[k])->offset;
  PointMatrix out(static_cast<Eigen::Index>(cloud.width) * cloud.height, 3);
  Eigen::Index i = 0;
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::uint8_t* base = cloud.data.data() + static_cast<std::size_t>(row) * cloud.row_step;
    for (std::uint32_t col = 0; col < cloud.width; ++col, ++i) {
      const std::uint8_t* point = base + static_cast<std::size_t>(col) * cloud.point_step;
      for (int k = 0; k < 3; ++k) std::memcpy(&out(i, k), point + offset[k], sizeof(float));
    }
  }
  return out;
}

RobotPose poseFromTransform(const geometry_msgs::Transform& t) {
  RobotPose pose;
  pose.x = t.translation.x;
  pose.y = t.translation.y;
  pose.z = t.translation.z;
  pose.yaw = tf2::getYaw(t.rotation);
  return pose;
}

std::int8_t occupancyFromCostmapValue(std::uint8_t value) {
  if (value == costmap_values::kNoInformation) return -1;
  if (value > costmap_values::kMaxTraversable) return 100;
  return static_cast<std::int8_t>(std::lround(value * 99.0 / costmap_values::kMaxTraversable));
}

nav_msgs::OccupancyGrid toOccupancyGrid(const WorldCostWindow& window, const std::string& frame,
                                        const ros::Time& stamp) {
  nav_msgs::OccupancyGrid grid;
  grid.header.frame_id = frame;
  grid.header.stamp = stamp;
  grid.info.map_load_time = stamp;
  grid.info.resolution = static_cast<float>(window.resolution);
  grid.info.width = static_cast<std::uint32_t>(window.size_x);
  grid.info.height = static_cast<std::uint32_t>(window.size_y);
  grid.info.origin.position.x = window.origin_x;
  grid.info.origin.position.y = window.origin_y;
  grid.info.origin.orientation.w = 1.0;
  grid.data.resize(window.data.size());
  for (std::size_t i = 0; i < window.data.size(); ++i) {
    grid.data[i] = occupancyFromCostmapValue(window.data[i]);
  }
  return grid;
}

terp::TerrainFrame toTerrainFrameMsg(const TerrainFrame& frame, const std::string& world_frame,
                                     const ros::Time& stamp) {
  terp::TerrainFrame msg;
  msg.header.frame_id = world_frame;
  msg.header.stamp = stamp;
  const RobotPose& pose = frame.elevation.pose;
  msg.x = pose.x;
  msg.y = pose.y;
  msg.yaw = pose.yaw;
  msg.size = static_cast<std::uint32_t>(frame.elevation.geometry.size);
  msg.resolution = frame.elevation.geometry.resolution;
  const auto floats = [](const Grid& g) {
    return std::vector<float>(g.data(), g.data() + g.size());
  };
  const auto flags = [](const MaskGrid& m) {
    std::vector<std::uint8_t> out(static_cast<std::size_t>(m.size()));
    for (Eigen::Index i = 0; i < m.size(); ++i) out[i] = m.data()[i] ? 1 : 0;
    return out;
  };
  msg.cost = floats(frame.cost.scaled);
  msg.lethal = flags(frame.cost.lethal);
  msg.elevation = floats(frame.elevation.elevation);
  msg.observed = flags(frame.elevation.observed);
  return msg;
}

sensor_msgs::Image toImage(const Grid& grid, const std::string& frame, const ros::Time& stamp) {
  sensor_msgs::Image image;
  image.header.frame_id = frame;
  image.header.stamp = stamp;
  image.height = static_cast<std::uint32_t>(grid.rows());
  image.width = static_cast<std::uint32_t>(grid.cols());
  image.encoding = "32FC1";
  image.is_bigendian = 0;
  image.step = image.width * sizeof(float);
  image.data.resize(static_cast<std::size_t>(image.step) * image.height);
  std::memcpy(image.data.data(), grid.data(), image.data.size());  // both row-major float
  return image;
}

TerrainCostmapROS::TerrainCostmapROS(ros::NodeHandle nh, tf2_ros::Buffer& tf,
                                     const std::set<std::string>& extra_params)
    : nh_(nh), tf_(tf) {
  std::set<std::string> known = terp_common::fieldNames<TerrainCostmapParams>();
  const std::set<std::string> ros_names = terp_common::fieldNames<CostmapRosParams>();
  known.insert(ros_names.begin(), ros_names.end());
  known.insert(extra_params.begin(), extra_params.end());
  terp_common::rejectUnknownParams(nh_, known);
  ros_params_ = terp_common::readParams<CostmapRosParams>(nh_);
  core_params_ = terp_common::readParams<TerrainCostmapParams>(nh_);
  core_ = std::make_unique<TerrainCostmap>(core_params_);
  reconfigure_ = std::make_unique<
      terp_common::ParamsReconfigure<terp::TerpCostmapConfig, TerrainCostmapParams>>(
      nh_, core_params_, [this](const TerrainCostmapParams& next) {
        auto core = std::make_unique<TerrainCostmap>(next);  // throws for a bad model: rejected
        std::lock_guard<std::mutex> lock(mutex_);
        core_ = std::move(core);
        core_params_ = next;
        last_cloud_ = ros::Time();
        terp_common::publishInForce(nh_, next);
        ROS_WARN("terp costmap: new parameters: the elevation map starts afresh");
      });
  cloud_sub_ = nh_.subscribe(ros_params_.cloud_topic, 2, &TerrainCostmapROS::onCloud, this);
  if (ros_params_.publish_debug) {
    normalized_pub_ = nh_.advertise<sensor_msgs::Image>("normalized_elevation", 1);
    attention_pub_ = nh_.advertise<sensor_msgs::Image>("attention", 1);
    cost_pub_ = nh_.advertise<sensor_msgs::Image>("cost", 1);
  }
  terp_common::publishInForce(nh_, ros_params_);
  terp_common::publishInForce(nh_, core_params_);
  ROS_INFO("terp costmap: attention %s, %d x %d cells of %.2f m, cloud from '%s'",
           core_->attentionModel().description().c_str(), core_params_.elevation.grid_size,
           core_params_.elevation.grid_size, core_params_.elevation.resolution,
           cloud_sub_.getTopic().c_str());
}

void TerrainCostmapROS::onCloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
  const std::string bad = checkCloudLayout(*msg);
  if (!bad.empty()) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++counters_.malformed;
    ROS_WARN_THROTTLE(2.0, "terp costmap: dropped a malformed cloud (%zu so far): %s",
                      counters_.malformed, bad.c_str());
    return;
  }
  geometry_msgs::TransformStamped sensor, robot;
  const ros::Duration timeout(ros_params_.tf_timeout);
  try {
    sensor = tf_.lookupTransform(ros_params_.global_frame, msg->header.frame_id, msg->header.stamp,
                                 timeout);
    robot = tf_.lookupTransform(ros_params_.global_frame, ros_params_.robot_frame,
                                msg->header.stamp, timeout);
  } catch (const tf2::TransformException& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++counters_.no_transform;
    ROS_WARN_THROTTLE(2.0, "terp costmap: dropped a cloud without a transform (%zu so far): %s",
                      counters_.no_transform, e.what());
    return;
  }
  const PointMatrix points = cloudPoints(*msg);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!insert(points, robot, sensor, msg->header.stamp)) return;
  }
  if (on_inserted_) on_inserted_();
}

bool TerrainCostmapROS::insert(const PointMatrix& points_sensor,
                               const geometry_msgs::TransformStamped& robot,
                               const geometry_msgs::TransformStamped& sensor,
                               const ros::Time& stamp) {
  InsertStats stats;
  try {
    stats = core_->addSensorCloud(points_sensor, tf2::transformToEigen(sensor),
                                  poseFromTransform(robot.transform), stamp.toSec());
  } catch (const std::invalid_argument& e) {  // a pose the map cannot hold: not finite, too far
    ++counters_.bad_pose;
    ROS_WARN_THROTTLE(2.0, "terp costmap: dropped a cloud (%zu so far): %s", counters_.bad_pose,
                      e.what());
    return false;
  }
  ++counters_.used;
  if (stats.non_finite > 0) {
    counters_.points_dropped += stats.non_finite;
    ROS_WARN_THROTTLE(10.0, "terp costmap: %zu non-finite points dropped so far",
                      counters_.points_dropped);
  }
  last_cloud_ = stamp;
  return true;
}

std::optional<MemoryWindow> TerrainCostmapROS::memoryWindow(const Eigen::AlignedBox2d& box) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (core_->memory() == nullptr) return std::nullopt;
  return core_->memory()->window(box);
}

std::optional<TerrainFrame> TerrainCostmapROS::update(std::string& why) {
  const ros::Time last = lastCloudStamp();
  if (last.isZero()) {
    why = "no cloud received on '" + cloud_sub_.getTopic() + "' yet";
    return std::nullopt;
  }
  const double age = (ros::Time::now() - last).toSec();
  if (age > ros_params_.cloud_timeout) {
    why = "the newest cloud is " + std::to_string(age) + " s old (cloud_timeout " +
          std::to_string(ros_params_.cloud_timeout) + " s)";
    return std::nullopt;
  }
  geometry_msgs::TransformStamped robot;
  try {
    robot = tf_.lookupTransform(ros_params_.global_frame, ros_params_.robot_frame, ros::Time(0),
                                ros::Duration(ros_params_.tf_timeout));
  } catch (const tf2::TransformException& e) {
    why = std::string("no robot pose: ") + e.what();
    return std::nullopt;
  }
  TerrainFrame frame;
  {
    // A reconfiguration may have replaced the core (and its map) since the checks above.
    std::lock_guard<std::mutex> lock(mutex_);
    if (last_cloud_.isZero()) {
      why = "the map was reset (new parameters); waiting for the next cloud";
      return std::nullopt;
    }
    try {
      frame = core_->compute(poseFromTransform(robot.transform));
    } catch (const std::invalid_argument& e) {  // a robot pose the map cannot hold
      why = e.what();
      return std::nullopt;
    }
  }
  if (ros_params_.publish_debug) {
    normalized_pub_.publish(toImage(frame.normalized_elevation, ros_params_.robot_frame, last));
    attention_pub_.publish(toImage(frame.attention, ros_params_.robot_frame, last));
    cost_pub_.publish(toImage(frame.cost.scaled, ros_params_.robot_frame, last));
  }
  return frame;
}

TerrainCostmapROS::~TerrainCostmapROS() {
  // No callback may run into members being destroyed.
  cloud_sub_.shutdown();
  reconfigure_.reset();
}

TerrainCostmapParams TerrainCostmapROS::coreParams() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return core_params_;
}

CloudCounters TerrainCostmapROS::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

ros::Time TerrainCostmapROS::lastCloudStamp() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_cloud_;
}

void TerrainCostmapROS::reset() {
  std::lock_guard<std::mutex> lock(mutex_);
  core_->clear();
  last_cloud_ = ros::Time();
}

}  // namespace terp_costmap_layer
