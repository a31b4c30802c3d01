// The robot's planar state and one rolled-out (v, omega) sample: what the velocity stage's
// generator produces and its critics score.
//
// Frame: everything is metric in one planar frame (the "grid frame"), in which the cost-map is
// placed by a CellMapping. TERP's heading-aligned cost-map uses the robot frame of the map's
// time; a costmap_2d window uses the world frame.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

namespace terp_local_planner {

/// Planar state in the grid frame.
struct RobotState {
  double x = 0, y = 0, yaw = 0;  ///< [m, m, rad]
  double v = 0, omega = 0;       ///< current command [m/s, rad/s]
  bool isFinite() const {
    return std::isfinite(x) && std::isfinite(y) && std::isfinite(yaw) && std::isfinite(v) &&
           std::isfinite(omega);
  }
};

/// One (v, omega) sample and its rollout.
struct Trajectory {
  double v = 0, omega = 0;             ///< [m/s, rad/s]
  std::vector<Eigen::Vector3d> poses;  ///< (x, y, yaw) after each sim_dt, the start excluded
  /// Where the rollout ends [m] (the origin for an empty rollout).
  Eigen::Vector2d end() const {
    return poses.empty() ? Eigen::Vector2d::Zero() : Eigen::Vector2d(poses.back().head<2>());
  }
};

}  // namespace terp_local_planner
