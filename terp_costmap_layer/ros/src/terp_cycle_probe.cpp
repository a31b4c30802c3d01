// terp_cycle_probe: the control of a soak test (terp_training.ros.soak, launch/soak.launch). It
// runs one fixed cost-map cycle at ~rate: the core's compute() and the resampling to the output
// grid of terp_costmap_node, on the same map, at the same pose, every time, so every cycle does the
// same work (the column window does not move, no column is re-read). It publishes ~cycle_ms and
// ~cycle_cpu_ms as the nodes do (terp_common/cycle_publisher.h). Whatever spread its cycle times
// show is the machine's (other processes, the hypervisor, the caches they evict), not the work's:
// a node's slow cycle means something only when it is slower than the probe's.
// Parameters (all under ~): rate [Hz, 1..100, default 10], attention_model ("uniform" or a
// TorchScript file, default "uniform"), output_resolution [m/cell, default 0.25].
#include <ros/ros.h>

#include <cmath>
#include <exception>
#include <memory>
#include <string>

#include "terp_common/cycle_publisher.h"
#include "terp_costmap_layer/terrain_costmap.h"

namespace {

// A rolling height field over the square the grid reaches (0.05 m apart), seen from the robot.
terp_costmap_layer::PointMatrix fixedCloud(double reach) {
  const double spacing = 0.05;
  const int side = static_cast<int>(2.0 * reach / spacing) + 1;
  terp_costmap_layer::PointMatrix points(static_cast<Eigen::Index>(side) * side, 3);
  Eigen::Index k = 0;
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j, ++k) {
      const double x = -reach + i * spacing, y = -reach + j * spacing;
      points.row(k) << static_cast<float>(x), static_cast<float>(y),
          static_cast<float>(0.3 * std::sin(0.7 * x) * std::cos(0.5 * y));
    }
  }
  return points;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "terp_cycle_probe");
  ros::NodeHandle pnh("~");
  const double rate = pnh.param("rate", 10.0);
  const double output_resolution = pnh.param("output_resolution", 0.25);
  terp_costmap_layer::TerrainCostmapParams params;
  params.attention.attention_model = pnh.param("attention_model", std::string("uniform"));
  if (!(rate >= 1.0 && rate <= 100.0) || !(output_resolution > 0.0)) {
    ROS_FATAL("terp_cycle_probe: rate must lie in [1, 100] Hz and output_resolution be > 0");
    return 1;
  }
  std::unique_ptr<terp_costmap_layer::TerrainCostmap> costmap;
  try {
    costmap = std::make_unique<terp_costmap_layer::TerrainCostmap>(params);
  } catch (const std::exception& e) {
    ROS_FATAL("terp_cycle_probe: %s", e.what());
    return 1;
  }
  const terp_costmap_layer::RobotPose pose{};  // at the origin, heading along x
  const double reach =
      terp_costmap_layer::GridGeometry{params.elevation.grid_size, params.elevation.resolution}
          .halfDiagonal();
  costmap->addCloud(fixedCloud(reach), pose);
  costmap->compute(pose);  // the window is placed: from now on every compute() reads the same
  const terp_common::CyclePublisher cycles(pnh);
  const ros::Timer timer = pnh.createTimer(ros::Duration(1.0 / rate), [&](const auto&) {
    const terp_common::CycleTimer cycle;
    const auto frame = costmap->compute(pose);
    const auto window =
        terp_costmap_layer::resampleToWorld(frame.costmap_values, frame.elevation.geometry,
                                            frame.elevation.pose, 0.0, 0.0, output_resolution);
    cycles.publish(cycle, terp_costmap_layer::extractionWork(frame.elevation));
    if (window.data.empty()) ROS_ERROR_ONCE("terp_cycle_probe: an empty output grid");
  });
  ROS_INFO("terp_cycle_probe: one fixed cost-map cycle at %.1f Hz (attention: %s)", rate,
           costmap->attentionModel().description().c_str());
  ros::spin();
  return 0;
}
