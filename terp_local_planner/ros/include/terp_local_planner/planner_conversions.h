// Conversions between ROS messages and the planner core's types, shared by terp_planner_node and
// the nav_core plugin: cost grids from messages, robot state from odometry, the command's safety
// clamp and the debug markers.
#pragma once

#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include <cstdint>
#include <string>

#include <terp/TerrainFrame.h>  // generated from msg/TerrainFrame.msg

#include "terp_local_planner/local_planner.h"
#include "terp_local_planner/planner_map.h"
#include "terp_local_planner/planner_ros_params.h"

namespace terp_local_planner {

/// From a TerrainFrame message (terp_costmap_node's ~terrain_frame): its float cost, lethal
/// cells, E and observed mask on the heading-aligned grid placed at the message's pose, exactly
/// what the benchmark hands the planner in process. Throws std::invalid_argument saying what is
/// wrong: an odd or zero size, a resolution or pose that is not finite and positive, an array of
/// another length than size^2, and whatever makePlannerMap() refuses (NaN or inf in cost or E).
PlannerMap fromTerrainFrame(const terp::TerrainFrame& msg);

/// From an OccupancyGrid (terp_costmap_node's ~costmap encoding: 0..99 for the scaled cost
/// 0..c_max): 0..99 decode onto 0..`c_max` of TERP's 0..100 scale, 100 and -1 (unknown) are
/// lethal. No elevation: the tilt checks are off. Throws std::invalid_argument for a rotated
/// origin or a data size that does not match width x height.
PlannerMap fromOccupancyGrid(const nav_msgs::OccupancyGrid& grid, double c_max);

/// From costmap_2d values (size_x x size_y, row-major from the origin corner; the TERP layer
/// writes the scaled cost 0..c_max as 0..252): 0..252 decode onto 0..`c_max`, 253 (inscribed),
/// 254 (lethal) and 255 (unknown) are lethal. No elevation: the tilt checks are off.
PlannerMap fromCostmapValues(const std::uint8_t* data, int size_x, int size_y, double origin_x,
                             double origin_y, double resolution, double c_max);

/// Marks lethal the cells of `map` whose centre lies on a LETHAL_OBSTACLE (254) cell of the
/// costmap_2d grid `values` (size_x x size_y from the corner (origin_x, origin_y)): what other
/// layers (an obstacle layer, a static map) found. Unknown (255) and inscribed (253) cells are
/// left to the frame: the planner treats unknown ground its own way and inflates lethal cells by
/// its own footprint. Returns the number of cells that became lethal.
std::size_t addLethalCells(PlannerMap& map, const std::uint8_t* values, int size_x, int size_y,
                           double origin_x, double origin_y, double resolution);

/// Pose from the odometry's pose, (v, omega) from its twist (base frame).
RobotState stateFromOdometry(const nav_msgs::Odometry& odom);

/// The command to send: the core's commandWithinLimits() as a Twist (never NaN, never outside
/// the limits; the back-off reverses).
geometry_msgs::Twist safeTwist(double v, double omega, const PlannerParams& limits);

/// The arc's candidate cells (points), the least-cost path (line strip) and the waypoint
/// (sphere) in `frame`; the candidates are placed with `mapping` of the map they were chosen on.
visualization_msgs::MarkerArray planMarkers(const PlannerOutput& out, const LocalPlanner& planner,
                                            const CellMapping& mapping, const std::string& frame,
                                            const ros::Time& stamp);

}  // namespace terp_local_planner
