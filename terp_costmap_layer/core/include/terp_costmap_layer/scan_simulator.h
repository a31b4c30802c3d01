// A VLP-16-like spinning LiDAR cast against a height field z = h(x, y). Support code for tests,
// the benchmark and the demo (one implementation, bound to Python); not part of the perception
// chain, which only ever receives point clouds.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>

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

/// Bilinear interpolation in a row-major height grid: heights(iy, ix) is the height at world
/// (origin_x + ix * resolution, origin_y + iy * resolution); outside, the nearest edge value.
HeightField gridHeightField(Grid heights, double origin_x, double origin_y, double resolution);

}  // namespace terp_costmap_layer
