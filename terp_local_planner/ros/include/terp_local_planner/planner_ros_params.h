// Parameters of the planner core's ROS side (node and plugin). ROS-free, so that the Python
// module can list them too (docs/parameters.md is generated from them).
#pragma once

#include <string>

#include "terp_local_planner/params.h"

namespace terp_local_planner {

/// The velocity_policy value that selects the classic DWA choice.
inline constexpr const char* kClassicPolicy = "classic";
/// The node's map_input values: terp/TerrainFrame on `terrain_frame` (cost, lethal, E, observed:
/// what the benchmark plans on), or nav_msgs/OccupancyGrid on `costmap` (any cost-map; no E, so
/// the tilt checks are off).
inline constexpr const char* kTerrainFrameInput = "terrain_frame";
inline constexpr const char* kOccupancyGridInput = "occupancy_grid";

/// Settings of the ROS side (the core's are PlannerParams, read from the same namespace).
/// velocity_policy: the node and the plugin run shippedPolicy() (planner_factory.h) when it is not
/// set.
struct PlannerRosParams {
  std::string global_frame = "odom";  ///< frame of the cost-map, the odometry and the plan
  double control_rate = 10.0;         ///< [Hz] standalone node: cmd_vel rate
  double costmap_timeout = 1.0;       ///< [s] an older cost-map stops the robot
  double odom_timeout = 0.5;          ///< [s] older odometry stops the robot
  std::string velocity_policy = kClassicPolicy;  ///< DWA-RL TorchScript file, or "classic"
  bool publish_markers = true;                   ///< arc candidates, least-cost path and waypoint
  /// sensor_msgs/LaserScan of obstacles for the velocity stage ("" for none; see ScanObstacles)
  std::string scan_topic = "scan";
  double scan_range = 8.0;    ///< [m] longer beams are ignored (the DWA-RL ring's 8 m)
  double scan_timeout = 0.5;  ///< [s] an older newest scan gives no obstacle frames
  double tf_timeout = 0.1;    ///< [s] wait for a scan's transform into global_frame
  std::string map_input = kTerrainFrameInput;  ///< standalone node: what it plans on (above)
  /// C_max of the TERP cost-map a grid input encodes (0..252 costmap_2d values or 0..99 of an
  /// OccupancyGrid stand for the scaled cost 0..c_max): how grid costs are decoded.
  double costmap_c_max = 80.0;
  /// move_base plugin: the TERP layer whose frames it plans on (its namespace, relative to
  /// move_base's, or absolute; "" = the master grid, tilt-blind)
  std::string terrain_layer = "local_costmap/terp_terrain";

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"global_frame", "", 0, 0, "frame of cost-map, odometry and plan"}, s.global_frame);
    f(ParamField{"control_rate", "Hz", 0.5, 100.0, "standalone node: cmd_vel rate"},
      s.control_rate);
    f(ParamField{"costmap_timeout", "s", 0.01, 600.0, "older cost-map: stop"}, s.costmap_timeout);
    f(ParamField{"odom_timeout", "s", 0.01, 600.0, "older odometry: stop"}, s.odom_timeout);
    f(ParamField{"velocity_policy", "", 0, 0, "DWA-RL TorchScript file, or 'classic' (DWA)"},
      s.velocity_policy);
    f(ParamField{"publish_markers", "", 0, 0, "publish arc, path and waypoint markers"},
      s.publish_markers);
    f(ParamField{"scan_topic", "", 0, 0, "LaserScan of obstacles ('' for none)"}, s.scan_topic);
    f(ParamField{"scan_range", "m", 0.1, 100.0, "longer beams are ignored"}, s.scan_range);
    f(ParamField{"scan_timeout", "s", 0.01, 600.0, "older scan: no obstacle frames"},
      s.scan_timeout);
    f(ParamField{"tf_timeout", "s", 0.0, 10.0, "wait for a scan's transform"}, s.tf_timeout);
    f(
        ParamField{
            "map_input", "", 0, 0,
            "standalone node: 'terrain_frame' (terp/TerrainFrame: cost, E; the tilt checks "
            "on) or 'occupancy_grid' (nav_msgs/OccupancyGrid on costmap; the tilt checks off)"},
        s.map_input);
    f(ParamField{"costmap_c_max", "", 1.0, 100.0,
                 "C_max of the TERP cost-map a grid input encodes: grid values decode onto "
                 "0..costmap_c_max"},
      s.costmap_c_max);
    f(ParamField{"terrain_layer", "", 0, 0,
                 "move_base plugin: the TERP layer (namespace under move_base's, or absolute) "
                 "whose frames it plans on; '' = the master grid only, the tilt checks off"},
      s.terrain_layer);
  }
  void validate() const {
    checkRanges(*this);
    if (global_frame.empty()) throw ParameterError("parameter 'global_frame' must not be empty");
    if (map_input != kTerrainFrameInput && map_input != kOccupancyGridInput) {
      throw ParameterError(
          "parameter 'map_input' must be 'terrain_frame' or 'occupancy_grid', "
          "got '" +
          map_input + "'");
    }
  }
};

/// Settings of the move_base global planner (TerpGlobalPlanner), under its own namespace; the
/// core's keys it reads from planner_namespace.
struct GlobalPlannerRosParams {
  /// The TERP layer (mode memory) whose memory the route is planned over: its namespace,
  /// relative to move_base's, or absolute. The plugin's default is "<its costmap>/terp_terrain".
  std::string terrain_layer = "global_costmap/terp_terrain";
  /// Where the core's keys (inflation_radius, the tilt limits, unknown_cost, route_*) are read,
  /// relative to move_base's namespace or absolute; "" = the global planner's own namespace.
  std::string planner_namespace = "TerpLocalPlannerROS";

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"terrain_layer", "", 0, 0,
                 "the TERP layer in mode memory whose memory the route is planned over "
                 "(namespace under move_base's, or absolute; default '<costmap>/terp_terrain')"},
      s.terrain_layer);
    f(ParamField{"planner_namespace", "", 0, 0,
                 "where the planner core's keys are read (under move_base's, or absolute): the "
                 "local planner's, so both share one set; '' = this planner's own"},
      s.planner_namespace);
  }
  void validate() const {
    checkRanges(*this);
    if (terrain_layer.empty()) throw ParameterError("parameter 'terrain_layer' must not be empty");
  }
};

}  // namespace terp_local_planner
