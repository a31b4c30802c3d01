// A kinematic Husky on a height grid: the fast training simulator's robot (docs/simulation.md).
//
// It drives exactly as commanded (the speed along the ground and the yaw rate, clipped to the
// limits), and stands on the ground as restOnGround() puts it: the same four wheel contacts and
// chassis box the tilt critic and the benchmark's line statistics judge by. It has no dynamics:
// no slip, no bounce, no tipping beyond the plane of its wheels. What it reports is what the
// outcome rules read: the pose and its tilt, whether the chassis touches the ground, and which
// obstacles the body touches.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "terp_local_planner/stability.h"

namespace terp_local_planner {

/// The Husky's BodyGeometry as a rigid body on wheels of its radius (husky.urdf: 0.17775 m).
inline BodyGeometry huskyBody() {
  BodyGeometry b;
  b.wheel_radius = 0.17775;
  b.rigid = true;
  return b;
}

struct KinematicHuskyParams {
  double max_v = 1.0;       ///< [m/s] speed limit, both ways (Husky datasheet)
  double max_omega = 2.0;   ///< [rad/s] yaw-rate limit, both ways
  double control_dt = 0.1;  ///< [s] one step()
  int substeps = 4;         ///< integration steps per step() (>= 1)
  /// Side slip: where |tan roll| exceeds the wheels' friction along their axles, the robot slides
  /// downhill across its heading at slip_gain x the excess [m/s] (0: never). Fitted to pybullet's
  /// Husky on the training block (`terp_training.bench.fast_world slip`).
  double lateral_friction = 0.3;  ///< [-] HuskyParams: friction x lateral_friction_scale
  double slip_gain = 1.0;         ///< [m/s]
  double wheel_width = 0.1143;    ///< [m] husky.urdf
  double wheel_offset = 0.2854;   ///< [m] the wheels' centre planes from the middle (husky.urdf)
  /// The stance model: a rigid body (three wheels carry it on twisted ground) whose wheels have
  /// the Husky's radius (husky.urdf), so they climb onto a kerb as the physics' cylinders do.
  BodyGeometry body = huskyBody();
  /// Throws std::invalid_argument naming the first value out of range.
  void validate() const;
};

/// A vertical cylinder's footprint [m]: what the robot may touch.
struct Disc {
  double x = 0, y = 0, radius = 0;
};

struct KinematicHuskyState {
  double t = 0;                         ///< [s] since reset()
  double x = 0, y = 0, z = 0;           ///< [m] base_footprint in the world
  double roll = 0, pitch = 0, yaw = 0;  ///< [rad] ZYX, as HuskyWorld reports them
  double v = 0, omega = 0;              ///< [m/s] along the body's x, [rad/s] about world z
  double up_z = 1;                      ///< z of the body's up axis
  bool chassis_contact = false;         ///< the ground rises above the clearance under the box
  double protrusion = 0;                ///< [m] Stance::protrusion
  std::vector<int> touched;             ///< indices of the discs the body touches
};

class KinematicHusky {
 public:
  /// heights(iy, ix): the ground at world (origin_x + ix resolution, origin_y + iy resolution)
  /// [m], bilinear between samples. Throws std::invalid_argument for a grid smaller than 2 x 2, a
  /// non-finite height, a non-positive resolution or invalid params.
  KinematicHusky(Grid heights, double origin_x, double origin_y, double resolution,
                 KinematicHuskyParams params = {});

  /// Stands the robot at (x, y) facing yaw, at rest. Throws std::invalid_argument where a wheel
  /// would stand off the grid.
  const KinematicHuskyState& reset(double x, double y, double yaw);
  /// Replaces the obstacles (radius > 0, else std::invalid_argument); their contacts count from
  /// the next step() (or now, with touching()).
  void setDiscs(std::vector<Disc> discs);
  /// Drives (v, omega) for control_dt, clipped to the limits; returns the new state. Where a
  /// wheel would leave the grid the robot stops at the last pose that stood on it.
  const KinematicHuskyState& step(double v, double omega);
  const KinematicHuskyState& state() const { return state_; }
  const KinematicHuskyParams& params() const { return params_; }
  /// The stance at a pose, nullopt off the grid.
  std::optional<Stance> stanceAt(double x, double y, double yaw) const;

 private:
  void settle(const Stance& s);
  std::vector<int> touching() const;

  Grid heights_;
  CellMapping mapping_;
  KinematicHuskyParams params_;
  std::vector<Disc> discs_;
  KinematicHuskyState state_;
};

/// The true ground around a robot as a max-z map keeps it: the simulators' ground-truth
/// perception (docs/simulation.md). Heights in double, as the terrain generator makes them.
class TerrainSampler {
 public:
  using Heights = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  /// heights(iy, ix) at world (origin_x + ix resolution, origin_y + iy resolution) [m]. Throws
  /// std::invalid_argument for a grid smaller than 2 x 2, a non-finite height or a non-positive
  /// resolution.
  TerrainSampler(Heights heights, double origin_x, double origin_y, double resolution);

  /// The height [m] at world (x, y), bilinear between samples; NaN outside the sampled area.
  double heightAt(double x, double y) const;

  struct Elevation {
    Grid elevation;     ///< [m] relative to reference_z; 0 where not observed
    MaskGrid observed;  ///< every sample of the cell lies on the terrain
  };
  /// The n x n heading-aligned grid of a robot at (x, y, yaw) with cells of `resolution` [m]:
  /// each cell holds the highest of k x k bilinear samples at the centres of its k x k sub-cells,
  /// less reference_z; a cell with a sample off the terrain is not observed. Throws
  /// std::invalid_argument for n < 1, k < 1 or a non-positive resolution.
  Elevation maxElevation(int n, double resolution, int k, double x, double y, double yaw,
                         double reference_z) const;

 private:
  Heights heights_;
  double origin_x_, origin_y_, resolution_, inverse_resolution_;
};

}  // namespace terp_local_planner
