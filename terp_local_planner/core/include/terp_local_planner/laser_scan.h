// A planar laser scan's hits as the velocity stage's obstacle points. The ROS adapters convert a
// sensor_msgs/LaserScan with it, and the simulator its own ring (through the bindings), so both
// see the same points from the same float32 ranges.
#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace terp_local_planner {

/// The beams of a scan: beam i points at angle_min + i * angle_increment [rad] in the scan's
/// frame, ranges [m] as sensor_msgs/LaserScan carries them (inf or NaN: no return).
struct PlanarScan {
  double angle_min = 0;
  double angle_increment = 0;
  double range_min = 0;  ///< [m] nearer returns are not trusted
  double range_max = 0;  ///< [m] farther returns are not trusted
};

/// The hits of `ranges`, transformed by `to_planning` (scan frame -> planning frame), as planar
/// points [m]: one per beam whose range is finite, within [range_min, range_max] and at most
/// `max_range` (REP 117: other values are no return, or too near to trust). A scan whose angles
/// or range limits are not finite gives none.
std::vector<Eigen::Vector2d> planarScanPoints(const PlanarScan& scan,
                                              const std::vector<float>& ranges,
                                              const Eigen::Isometry3d& to_planning,
                                              double max_range);

}  // namespace terp_local_planner
