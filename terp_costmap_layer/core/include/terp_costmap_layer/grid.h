// Grid types and the robot-centred, heading-aligned indexing every TERP grid uses.
//
// Convention (paper Sec. III-A, Eq. 1, with the paper's "(0, 0)" being our centre cell):
//   - a grid is n x n, n even, stored row-major (the same memory layout as numpy and torch);
//   - the robot sits at the centre of cell (n/2, n/2);
//   - row index r decreases straight ahead of the robot: row n/2 - k is k cells ahead;
//   - column index c decreases to the robot's left: column n/2 - k is k cells to the left.
// So the cell (r, c) has its centre at robot-frame coordinates
//   x_forward = (n/2 - r) * res,   y_left = (n/2 - c) * res,
// and shown as an image (row 0 at the top) "ahead" is up and "left" is left.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace terp_costmap_layer {

/// A float grid in row-major order (numpy/torch layout).
using Grid = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// A boolean mask grid (e.g. "observed") in row-major order.
using MaskGrid = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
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

/// Size and resolution of a robot-centred heading-aligned grid, and its index <-> metre maps.
struct GridGeometry {
  int size = 40;            ///< n [cells], even
  double resolution = 0.5;  ///< [m/cell]

  int centre() const { return size / 2; }
  /// Robot-frame x (forward) [m] of the centre of row r.
  double rowToForward(int r) const { return (centre() - r) * resolution; }
  /// Robot-frame y (left) [m] of the centre of column c.
  double colToLeft(int c) const { return (centre() - c) * resolution; }
  /// Row whose cell contains robot-frame x (forward) [m]; may lie outside [0, n).
  int forwardToRow(double forward) const {
    return centre() - static_cast<int>(std::floor(forward / resolution + 0.5));
  }
  /// Column whose cell contains robot-frame y (left) [m]; may lie outside [0, n).
  int leftToCol(double left) const {
    return centre() - static_cast<int>(std::floor(left / resolution + 0.5));
  }
  bool contains(int r, int c) const { return r >= 0 && r < size && c >= 0 && c < size; }
  /// Half the diagonal of the covered square [m]: every cell lies within this radius.
  double halfDiagonal() const { return (size / 2 + 1) * resolution * std::sqrt(2.0); }
};

}  // namespace terp_costmap_layer
