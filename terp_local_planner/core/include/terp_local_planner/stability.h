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

/// The Husky's body as the ground meets it: its wheel contacts, and the chassis box between them
/// (husky.urdf's collision box; the front and rear bumpers lie inside it).
struct BodyGeometry {
  WheelContacts wheels;
  double chassis_length = 1.0074;  ///< [m] bumper to bumper
  double chassis_width = 0.5709;   ///< [m] side to side
  double clearance = 0.136;        ///< [m] the box's bottom above the plane of the wheels
  int samples_along = 11;          ///< ground samples under the box, bumper to bumper (>= 2)
  int samples_across = 5;          ///< ... and side to side (>= 2)
  /// [m] 0: each wheel touches the ground at the point under its axle (the tilt critic's and the
  /// line statistics' model). > 0: a wheel of this radius rests on the highest ground its rim
  /// reaches along its rolling direction (a kerb lifts it before the axle is over it).
  double wheel_radius = 0;
  int rim_samples = 9;  ///< samples of the rim front to back when wheel_radius > 0 (>= 2)
  /// false: the least-squares plane through the four contacts (the tilt critic's and the line
  /// statistics' model). true: a rigid body without suspension, as the Husky is: it rests on the
  /// higher diagonal pair of contacts and on the one of the other two that tilts it less, the
  /// fourth wheel hanging (over a drop the body stays level on three wheels).
  bool rigid = false;
};

/// How a rigid body with four wheels stands on the ground at a pose: the least-squares plane
/// z = z + slope_ahead x + slope_left y (robot frame) through its four contact heights, and the
/// most the ground under its chassis box rises above that plane.
struct Stance {
  double z = 0;            ///< [m] the plane's height under the robot's centre (base_footprint)
  double slope_ahead = 0;  ///< dz/dx of the plane, x forward [m/m]
  double slope_left = 0;   ///< dz/dy of the plane, y left [m/m]
  Tilt tilt;               ///< the plane's roll and pitch (predictTilt()'s)
  /// [m] the highest ground under the box above the plane (may be negative: all of it below);
  /// above `clearance` the ground touches the chassis.
  double protrusion = 0;
  /// The box's samples that lie on the grid (the others are not judged); 0: protrusion unknown.
  int protrusion_samples = 0;
};

/// The stance of `body` at `pose` (x, y, yaw) [m, m, rad] on the ground of `elevation`: its
/// contacts' heights are groundHeight()'s (with a wheel radius, the highest the rim reaches), the
/// box is sampled on a samples_along x samples_across lattice from edge to edge. nullopt when
/// the ground under an axle lies off the grid. Throws std::invalid_argument for fewer than 2
/// samples along, across or on the rim, or a negative wheel radius.
std::optional<Stance> restOnGround(const Grid& elevation, const CellMapping& mapping,
                                   const Eigen::Vector3d& pose, const BodyGeometry& body);

}  // namespace terp_local_planner
