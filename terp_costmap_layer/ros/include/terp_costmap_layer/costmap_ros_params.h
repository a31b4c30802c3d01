// Parameters of the cost-map core's ROS side (node and layer). ROS-free, so that the Python
// module can list them too (docs/parameters.md is generated from them).
#pragma once

#include <string>

#include "terp_costmap_layer/params.h"

namespace terp_costmap_layer {

/// Settings of the ROS side (the core's are TerrainCostmapParams, read from the same namespace).
struct CostmapRosParams {
  std::string global_frame = "odom";  ///< world-fixed frame of the elevation map and the output
  std::string robot_frame = "base_footprint";  ///< frame whose pose the grid follows
  std::string cloud_topic = "cloud";  ///< sensor_msgs/PointCloud2 input (any frame with tf)
  double tf_timeout = 0.1;            ///< [s] wait for a cloud's or the robot's transform
  double cloud_timeout = 1.0;         ///< [s] no cloud for this long: the map is stale
  double update_rate = 5.0;           ///< [Hz] standalone node; 0: a cost-map per cloud
  double output_resolution = 0.25;    ///< [m/cell] standalone node: OccupancyGrid cells
  bool publish_debug = true;          ///< publish E_N, A and C as 32FC1 images

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"global_frame", "", 0, 0, "world-fixed frame of the map and output"},
      s.global_frame);
    f(ParamField{"robot_frame", "", 0, 0, "frame the robot-centred grid follows"}, s.robot_frame);
    f(ParamField{"cloud_topic", "", 0, 0, "PointCloud2 input topic"}, s.cloud_topic);
    f(ParamField{"tf_timeout", "s", 0.0, 10.0, "wait for a transform"}, s.tf_timeout);
    f(ParamField{"cloud_timeout", "s", 0.01, 600.0, "no cloud for this long: stale map"},
      s.cloud_timeout);
    f(ParamField{"update_rate", "Hz", 0.0, 100.0,
                 "standalone node: cost-map rate (0: one per cloud, as it arrives)"},
      s.update_rate);
    f(ParamField{"output_resolution", "m", 0.01, 10.0, "standalone node: OccupancyGrid cells"},
      s.output_resolution);
    f(ParamField{"publish_debug", "", 0, 0, "publish E_N, A and C images"}, s.publish_debug);
  }
  void validate() const {
    checkRanges(*this);
    if (global_frame.empty() || robot_frame.empty() || cloud_topic.empty()) {
      throw ParameterError(
          "parameters 'global_frame', 'robot_frame' and 'cloud_topic' must not be empty");
    }
  }
};

}  // namespace terp_costmap_layer
