// The one grid convention of TERP: grid types, and the index <-> metre conversions every core
// uses. test_grid.cpp pins it down.
//
// A TERP map is a robot-centred, heading-aligned n x n grid (paper Sec. III-A, Eq. 1, with the
// paper's "(0, 0)" being our centre cell):
//   - n is even; the grid is stored row-major (the memory layout of numpy and torch);
//   - the robot sits at the centre of cell (n/2, n/2);
//   - row index r decreases straight ahead of the robot: row n/2 - k is k cells ahead;
//   - column index c decreases to the robot's left: column n/2 - k is k cells to the left.
// So the cell (r, c) has its centre at robot-frame coordinates
//   x_forward = (n/2 - r) * res,   y_left = (n/2 - c) * res,
// and shown as an image (row 0 at the top) "ahead" is up and "left" is left.
//
// A point maps to the cell whose centre is nearest; a point on the border between two cells to
// the one of higher index (nearestIndex(): cell i covers fractional indices [i - 0.5, i + 0.5)).
// A world-aligned costmap_2d window placed by CellMapping::worldAligned() therefore maps points
// exactly as costmap_2d's worldToMap() does.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace terp_common {

/// A float grid in row-major order (numpy/torch layout).
using Grid = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// A boolean mask grid (e.g. "observed", "lethal") in row-major order.
using MaskGrid = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A cell index; may lie outside a grid (check with GridGeometry::contains or the grid's size).
struct Cell {
  int row = 0;
  int col = 0;
  bool operator==(const Cell& o) const { return row == o.row && col == o.col; }
  bool operator!=(const Cell& o) const { return !(*this == o); }
};

/// The index of the cell containing fractional index `x` (cell i covers [i - 0.5, i + 0.5)).
inline int nearestIndex(double x) {
  return static_cast<int>(std::floor(x + 0.5));
}

/// The distance [cells] from a point at fractional offset (dr, dc) [cells] from a cell's centre
/// to that cell's square; 0 inside it. The footprint test of the planner's terrain critic and
/// the path's inflation both read lethal cells by this.
inline double distanceToCellSquare(double dr, double dc) {
  return std::hypot(std::max(0.0, std::abs(dr) - 0.5), std::max(0.0, std::abs(dc) - 0.5));
}

/// Where the cells of a grid lie in a planar frame [m]: cell (r, c) is centred at
/// origin + r * row_step + c * col_step (the steps are orthogonal, of length `resolution`).
struct CellMapping {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< centre of cell (0, 0) [m]
  Eigen::Vector2d row_step{-0.5, 0.0};               ///< [m] from a cell to the next row's
  Eigen::Vector2d col_step{0.0, -0.5};               ///< [m] from a cell to the next column's

  /// TERP's heading-aligned n x n grid of a robot at (x, y, yaw) [m, m, rad] (the convention at
  /// the top of this file). With the default pose the planar frame is the robot frame.
  static CellMapping headingAligned(int n, double resolution, double x = 0, double y = 0,
                                    double yaw = 0) {
    const Eigen::Vector2d ahead(std::cos(yaw), std::sin(yaw)), left(-std::sin(yaw), std::cos(yaw));
    CellMapping m;
    m.origin = Eigen::Vector2d(x, y) + (n / 2) * resolution * (ahead + left);
    m.row_step = -resolution * ahead;
    m.col_step = -resolution * left;
    return m;
  }
  /// A world-aligned grid (costmap_2d): cell (r, c) centred at (ox + (c + .5) res, oy + (r + .5)
  /// res), with (ox, oy) the corner of cell (0, 0) [m].
  static CellMapping worldAligned(double origin_x, double origin_y, double resolution) {
    CellMapping m;
    m.origin = {origin_x + resolution / 2, origin_y + resolution / 2};
    m.row_step = {0.0, resolution};
    m.col_step = {resolution, 0.0};
    return m;
  }
  double resolution() const { return row_step.norm(); }
  /// Fractional (row, col) of point p [m]: integers at cell centres.
  Eigen::Vector2d cellCoordinates(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d d = p - origin;
    return {d.dot(row_step) / row_step.squaredNorm(), d.dot(col_step) / col_step.squaredNorm()};
  }
  /// The cell containing point p; may lie outside the grid.
  Cell cellOf(const Eigen::Vector2d& p) const {
    const Eigen::Vector2d rc = cellCoordinates(p);
    return {nearestIndex(rc.x()), nearestIndex(rc.y())};
  }
  /// The centre of cell c [m].
  Eigen::Vector2d centreOf(const Cell& c) const {
    return origin + c.row * row_step + c.col * col_step;
  }
};

/// Size and resolution of a robot-centred, heading-aligned grid, and its conversions in the robot
/// frame (x forward, y left). The same convention as CellMapping::headingAligned(size,
/// resolution), written out for the hot loops of the cost-map core.
struct GridGeometry {
  int size = 40;            ///< n [cells], even
  double resolution = 0.5;  ///< [m/cell]

  int centre() const { return size / 2; }
  /// Robot-frame x (forward) [m] of the centre of row r.
  double rowToForward(int r) const { return (centre() - r) * resolution; }
  /// Robot-frame y (left) [m] of the centre of column c.
  double colToLeft(int c) const { return (centre() - c) * resolution; }
  /// Row whose cell contains robot-frame x (forward) [m]; may lie outside [0, n).
  int forwardToRow(double forward) const { return nearestIndex(centre() - forward / resolution); }
  /// Column whose cell contains robot-frame y (left) [m]; may lie outside [0, n).
  int leftToCol(double left) const { return nearestIndex(centre() - left / resolution); }
  bool contains(int r, int c) const { return r >= 0 && r < size && c >= 0 && c < size; }
  /// Half the diagonal of the covered square [m]: every cell lies within this radius.
  double halfDiagonal() const { return (size / 2 + 1) * resolution * std::sqrt(2.0); }
  /// This grid placed around a robot at (x, y, yaw) [m, m, rad] of a planar frame.
  CellMapping placedAt(double x = 0, double y = 0, double yaw = 0) const {
    return CellMapping::headingAligned(size, resolution, x, y, yaw);
  }
};

}  // namespace terp_common
