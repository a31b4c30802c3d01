// The planner core's ROS side, shared by terp_planner_node and the nav_core plugin: cost grids
// from messages, robot state from odometry, the command's safety clamp and the debug markers.
#pragma once

#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include <cstdint>
#include <memory>
#include <string>

#include "terp_local_planner/local_planner.h"

namespace terp_local_planner {

/// Settings of the ROS side (the core's are PlannerParams, read from the same namespace).
struct PlannerRosParams {
  std::string global_frame = "odom";  ///< frame of the cost-map, the odometry and the plan
  double control_rate = 10.0;         ///< [Hz] standalone node: cmd_vel rate
  double costmap_timeout = 1.0;       ///< [s] an older cost-map stops the robot
  double odom_timeout = 0.5;          ///< [s] older odometry stops the robot
  std::string velocity_policy;        ///< DWA-RL TorchScript file; empty: the classic DWA choice
  bool publish_markers = true;        ///< arc candidates, least-cost path and waypoint

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"global_frame", "", 0, 0, "frame of cost-map, odometry and plan"}, s.global_frame);
    f(ParamField{"control_rate", "Hz", 0.5, 100.0, "standalone node: cmd_vel rate"},
      s.control_rate);
    f(ParamField{"costmap_timeout", "s", 0.01, 600.0, "older cost-map: stop"}, s.costmap_timeout);
    f(ParamField{"odom_timeout", "s", 0.01, 600.0, "older odometry: stop"}, s.odom_timeout);
    f(ParamField{"velocity_policy", "", 0, 0, "DWA-RL TorchScript file (empty: classic DWA)"},
      s.velocity_policy);
    f(ParamField{"publish_markers", "", 0, 0, "publish arc, path and waypoint markers"},
      s.publish_markers);
  }
  void validate() const;
};

/// The velocity policy a `velocity_policy` parameter names: null (the classic DWA choice) for "",
/// else the TorchScript DWA-RL file, loaded for `params`' window (throws ModelLoadError with the
/// path).
std::unique_ptr<VelocityPolicy> makeVelocityPolicy(const std::string& path,
                                                   const PlannerParams& params);

/// A world-aligned cost grid as the planner core reads it.
struct PlannerMap {
  Grid cost;        ///< 0..99
  MaskGrid lethal;  ///< lethal and unknown cells
  CellMapping mapping;
  CostMapView view() const { return CostMapView{&cost, &lethal, mapping}; }
};

/// From an OccupancyGrid (terp_costmap_node's encoding): 0..99 is the cost, 100 and -1 (unknown)
/// are lethal. Throws std::invalid_argument for a rotated origin or a data size that does not
/// match width x height.
PlannerMap fromOccupancyGrid(const nav_msgs::OccupancyGrid& grid);

/// From costmap_2d values (size_x x size_y, row-major from the origin corner): 0..252 scale
/// linearly onto 0..99, 253 (inscribed), 254 (lethal) and 255 (unknown) are lethal.
PlannerMap fromCostmapValues(const std::uint8_t* data, int size_x, int size_y, double origin_x,
                             double origin_y, double resolution);

/// Pose from the odometry's pose, (v, omega) from its twist (base frame).
RobotState stateFromOdometry(const nav_msgs::Odometry& odom);

/// The command to send: (0, 0) for a non-finite value, else clamped to [min_v, max_v] and
/// [-max_omega, max_omega]; never NaN, never outside the limits.
geometry_msgs::Twist safeTwist(double v, double omega, const VelocityParams& limits);

/// The arc's candidate cells (points), the least-cost path (line strip) and the waypoint
/// (sphere) in `frame`; the candidates are placed with `mapping` of the map they were chosen on.
visualization_msgs::MarkerArray planMarkers(const PlannerOutput& out, const LocalPlanner& planner,
                                            const CellMapping& mapping, const std::string& frame,
                                            const ros::Time& stamp);

}  // namespace terp_local_planner
