// terp_costmap_node: PointCloud2 + tf in, TERP's attention-weighted cost-map out, without
// move_base. Publishes ~terrain_frame (terp/TerrainFrame: the heading-aligned frame the planner
// node plans on, its float cost, lethal cells, E and observed mask) and ~costmap
// (nav_msgs/OccupancyGrid in global_frame for RViz and other consumers: 0..99 traversable cost,
// 100 lethal, -1 unknown) at update_rate, or one per cloud as it arrives (update_rate 0), both
// stamped with the newest cloud's time, ~cycle_ms and ~cycle_cpu_ms
// (std_msgs/Float32: the wall time and the thread's CPU time of each cost-map computed and
// published, for soak tests and profiling; terp_common/cycle_publisher.h), and the debug
// images of TerrainCostmapROS. Parameters: the core's and CostmapRosParams (docs/parameters.md),
// all under ~.
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <tf2_ros/transform_listener.h>

#include <exception>
#include <memory>

#include "terp_common/cycle_publisher.h"
#include "terp_costmap_layer/terrain_costmap_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "terp_costmap_node");
  ros::NodeHandle pnh("~");
  tf2_ros::Buffer tf;
  tf2_ros::TransformListener listener(tf);
  std::unique_ptr<terp_costmap_layer::TerrainCostmapROS> costmap;
  try {
    costmap = std::make_unique<terp_costmap_layer::TerrainCostmapROS>(pnh, tf);
  } catch (const std::exception& e) {
    ROS_FATAL("terp_costmap_node: %s", e.what());
    return 1;
  }
  const auto& rp = costmap->rosParams();
  ros::Publisher frame_pub = pnh.advertise<terp::TerrainFrame>("terrain_frame", 1);
  ros::Publisher pub = pnh.advertise<nav_msgs::OccupancyGrid>("costmap", 1);
  const terp_common::CyclePublisher cycles(pnh);
  const auto publish = [&] {
    const terp_common::CycleTimer timer;
    std::string why;
    const auto frame = costmap->update(why);
    if (!frame) {
      ROS_WARN_THROTTLE(5.0, "terp_costmap_node: no cost-map: %s", why.c_str());
      return;
    }
    const ros::Time stamp = costmap->lastCloudStamp();
    frame_pub.publish(terp_costmap_layer::toTerrainFrameMsg(*frame, rp.global_frame, stamp));
    const auto window =
        terp_costmap_layer::resampleToWorld(frame->costmap_values, frame->elevation.geometry,
                                            frame->elevation.pose, 0.0, 0.0, rp.output_resolution);
    pub.publish(terp_costmap_layer::toOccupancyGrid(window, rp.global_frame, stamp));
    cycles.publish(timer, terp_costmap_layer::extractionWork(frame->elevation));
  };
  ros::Timer update_timer;
  if (rp.update_rate > 0.0) {
    update_timer =
        pnh.createTimer(ros::Duration(1.0 / rp.update_rate), [&](const auto&) { publish(); });
  } else {
    costmap->setOnCloudInserted(publish);  // one cost-map per cloud, as soon as it is in
  }
  ros::spin();
  return 0;
}
