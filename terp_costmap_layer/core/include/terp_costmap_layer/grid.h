// The cost-map core's grid types. The grid convention itself (cell <-> metre, the robot in the
// centre cell, rows ahead, columns to the left) is terp_common/grid.h, shared with the planner.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

#include "terp_common/grid.h"

namespace terp_costmap_layer {

using terp_common::Grid;
using terp_common::GridGeometry;
using terp_common::MaskGrid;

/// costmap_2d cell values in row-major order.
using CostGrid = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// N x 3 points (x, y, z) [m], one per row.
using PointMatrix = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Planar robot pose in the world-fixed (odom) frame.
struct RobotPose {
  double x = 0.0;    ///< [m]
  double y = 0.0;    ///< [m]
  double z = 0.0;    ///< [m] height of the pose frame (see ElevationMapParams::robot_frame_height)
  double yaw = 0.0;  ///< [rad], counter-clockwise from the world x axis

  bool isFinite() const {
    return std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(yaw);
  }
};

}  // namespace terp_costmap_layer
