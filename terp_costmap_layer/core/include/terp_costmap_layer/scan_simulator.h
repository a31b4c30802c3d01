// A VLP-16-like spinning LiDAR cast against a height field z = h(x, y). Support code for tests,
// the benchmark and the demo (one implementation, bound to Python); not part of the perception
// chain, which only ever receives point clouds.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "terp_costmap_layer/grid.h"

namespace terp_costmap_layer {

/// Terrain height [m] at world (x, y) [m].
using HeightField = std::function<double(double x, double y)>;

struct ScanPattern {
  int rings = 16;                ///< laser rings, evenly spread over [min_elevation, max_elevation]
  int azimuth_samples = 1875;    ///< samples per revolution (16 x 1875 = 30 000 rays)
  double min_elevation = -15.0;  ///< [deg]
  double max_elevation = 15.0;   ///< [deg]
  double min_range = 0.5;        ///< [m]
  double max_range = 30.0;       ///< [m]
  double march_step = 0.1;       ///< [m] ray-marching step before bisection refinement
  double range_noise = 0.0;      ///< [m] standard deviation of Gaussian range noise
  /// [m] no terrain reaches above this height: a rising ray above it has missed (the default,
  /// +inf, marches every ray to max_range).
  double ceiling = std::numeric_limits<double>::infinity();
  std::uint32_t seed = 0;  ///< noise seed (deterministic)
};

/// Casts every ray of `pattern` from `sensor` (world x, y, z [m], yaw [rad]; horizontal sensor) and
/// returns the hit points in the world frame, one row each; rays that hit nothing within
/// max_range are omitted. Hits are exact to ~1 mm on terrain smoother than march_step.
PointMatrix simulateScan(const HeightField& terrain, const RobotPose& sensor,
                         const ScanPattern& pattern = {});

/// A vertical cylinder standing in a HeightfieldScene [m].
struct SceneCylinder {
  double x = 0, y = 0;             ///< axis
  double z_bottom = 0, z_top = 0;  ///< base and top heights
  double radius = 0;
};

/// What rays of a HeightfieldScene hit: range [m] along each (max_range where nothing) and
/// what: -1 nothing, 0 the terrain, 1 + i cylinder i.
struct RayHits {
  Eigen::VectorXd range;
  Eigen::VectorXi hit;
};

/// A height grid triangulated the way Bullet's heightfield shape (pybullet GEOM_HEIGHTFIELD)
/// triangulates it, plus vertical cylinders, for casting a simulated LiDAR's rays without the
/// physics engine. heights(iy, ix) is the height at world (origin_x + ix resolution,
/// origin_y + iy resolution); each cell is split along the diagonal from (ix + 1, iy) to
/// (ix, iy + 1), as Bullet's default. A ray's first crossing of a triangle (from either side),
/// or of a cylinder's side or caps, is its hit; the terrain ends at the grid's edge. Cells whose
/// highest corner a ray passes above, and blocks of 8 x 8 of them, are skipped whole.
class HeightfieldScene {
 public:
  /// Throws std::invalid_argument for a grid smaller than 2 x 2, a non-finite height or a
  /// non-positive resolution.
  HeightfieldScene(Grid heights, double origin_x, double origin_y, double resolution);

  /// Replaces the cylinders (each with z_top > z_bottom and radius > 0, else invalid_argument).
  void setCylinders(std::vector<SceneCylinder> cylinders);
  const std::vector<SceneCylinder>& cylinders() const { return cylinders_; }

  /// Casts a ray from `origin` along each row of `directions` (unit vectors) up to max_range.
  RayHits cast(const Eigen::Vector3d& origin, const Eigen::Ref<const Eigen::MatrixX3d>& directions,
               double max_range) const;

 private:
  double terrainHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_end) const;
  double cellHit(int ix, int iy, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t0,
                 double t1) const;

  static constexpr int kBlock = 8;
  Grid heights_;
  double origin_x_, origin_y_, resolution_;
  Grid cell_max_, block_max_;  // highest corner of each cell, of each block of cells
  std::vector<SceneCylinder> cylinders_;
};

/// Bilinear interpolation in a row-major height grid: heights(iy, ix) is the height at world
/// (origin_x + ix * resolution, origin_y + iy * resolution); outside, the nearest edge value.
HeightField gridHeightField(Grid heights, double origin_x, double origin_y, double resolution);

}  // namespace terp_costmap_layer
