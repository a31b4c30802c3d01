// The robot's roll and pitch on the ground of an elevation grid: what the tilt critic judges
// rollouts by (the stability check beyond the paper, docs/planner.md).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>

#include "terp_common/grid.h"

namespace terp_local_planner {

using terp_common::CellMapping;
using terp_common::Grid;
using terp_common::MaskGrid;

/// ZYX Euler angles [rad] of a body standing on a plane, as ROS (REP 103) and the simulator
/// report them: pitch > 0 nose down, roll > 0 left side up.
struct Tilt {
  double roll = 0, pitch = 0;
};

/// How far `t` is towards the limits [rad]: max(|roll| / roll_limit, |pitch| / pitch_limit);
/// above 1 beyond one of them.
inline double tiltRatio(const Tilt& t, double roll_limit, double pitch_limit) {
  return std::max(std::abs(t.roll) / roll_limit, std::abs(t.pitch) / pitch_limit);
}

/// Where the wheels touch the ground, in the robot frame: (+-wheelbase/2, +-track/2) [m].
struct WheelContacts {
  double wheelbase = 0.512;  ///< [m] front to rear contact (Husky)
  double track = 0.5708;     ///< [m] left to right contact (Husky)
};

/// The ground height at p [m]: bilinear between the centres of the four cells around it (a cell's
/// value is a sample at its centre); within half a cell beyond the outer centres, the border
/// values. nullopt outside the grid or where a cell read is not finite.
///
/// With `observed` (the cells whose height was measured, same shape; null = every cell), only
/// measured cells are read, their bilinear weights renormalised, and the height is unknown
/// (nullopt) where less than half of the weight lies on measured cells: a filled-in cell (with
/// LiDAR maps, behind a crest, the crest's height) says nothing about the ground under a wheel.
std::optional<double> groundHeight(const Grid& elevation, const CellMapping& mapping,
                                   const Eigen::Vector2d& p, const MaskGrid* observed = nullptr);

/// The tilt of a robot at `pose` (x, y, yaw) [m, m, rad] with its four wheel contacts on the
/// ground: the least-squares plane z = z0 + a x + b y (robot frame, x forward, y left) through the
/// four contact heights gives pitch = -atan(a) and roll = atan(b / sqrt(1 + a^2)). nullopt when a
/// contact lies off the grid.
///
/// With `observed`, a contact on unmeasured ground (groundHeight() unknown) is completed from the
/// other three (the plane through them); with two or more such contacts the tilt is unknown.
std::optional<Tilt> predictTilt(const Grid& elevation, const CellMapping& mapping,
                                const Eigen::Vector3d& pose, const WheelContacts& wheels,
                                const MaskGrid* observed = nullptr);

}  // namespace terp_local_planner
