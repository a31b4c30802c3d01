#include "terp_costmap_layer/scan_simulator.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace terp_costmap_layer {

PointMatrix simulateScan(const HeightField& terrain, const RobotPose& sensor,
                         const ScanPattern& pattern) {
  if (pattern.rings < 1 || pattern.azimuth_samples < 1 || !(pattern.march_step > 0) ||
      !(pattern.max_range > pattern.min_range) || std::isnan(pattern.ceiling) ||
      !sensor.isFinite()) {
    throw std::invalid_argument("simulateScan: invalid scan pattern or sensor pose");
  }
  constexpr double kDeg = M_PI / 180.0;
  std::mt19937 rng(pattern.seed);
  std::normal_distribution<double> noise(0.0, pattern.range_noise);
  std::vector<Eigen::Vector3f> hits;
  hits.reserve(static_cast<std::size_t>(pattern.rings) * pattern.azimuth_samples);
  for (int ring = 0; ring < pattern.rings; ++ring) {
    const double elevation =
        pattern.rings == 1
            ? pattern.min_elevation
            : pattern.min_elevation +
                  (pattern.max_elevation - pattern.min_elevation) * ring / (pattern.rings - 1);
    const double ce = std::cos(elevation * kDeg), se = std::sin(elevation * kDeg);
    for (int k = 0; k < pattern.azimuth_samples; ++k) {
      const double azimuth = sensor.yaw + 2.0 * M_PI * k / pattern.azimuth_samples;
      const double dx = ce * std::cos(azimuth), dy = ce * std::sin(azimuth), dz = se;
      const auto above = [&](double t) {
        return sensor.z + t * dz - terrain(sensor.x + t * dx, sensor.y + t * dy);
      };
      double prev = pattern.min_range;
      if (above(prev) <= 0) continue;  // starts inside the terrain
      double hit = -1;
      // A rising ray that is above the ceiling stays above the terrain.
      const double t_max =
          dz > 0 ? std::min(pattern.max_range, std::max(0.0, (pattern.ceiling - sensor.z) / dz))
                 : pattern.max_range;
      for (double t = prev + pattern.march_step; t <= t_max + pattern.march_step + 1e-9;
           prev = t, t += pattern.march_step) {
        if (t > pattern.max_range + 1e-9) break;
        if (above(t) > 0) continue;
        double lo = prev, hi = t;  // above(lo) > 0 >= above(hi)
        for (int i = 0; i < 20; ++i) {
          const double mid = 0.5 * (lo + hi);
          (above(mid) > 0 ? lo : hi) = mid;
        }
        hit = hi;
        break;
      }
      if (hit < 0) continue;
      if (pattern.range_noise > 0) hit = std::max(0.0, hit + noise(rng));
      hits.emplace_back(sensor.x + hit * dx, sensor.y + hit * dy, sensor.z + hit * dz);
    }
  }
  PointMatrix out(static_cast<Eigen::Index>(hits.size()), 3);
  for (std::size_t i = 0; i < hits.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = hits[i];
  return out;
}

HeightField gridHeightField(Grid heights, double origin_x, double origin_y, double resolution) {
  if (heights.rows() < 2 || heights.cols() < 2 || !(resolution > 0) || !heights.allFinite()) {
    throw std::invalid_argument(
        "gridHeightField: needs a finite grid of at least 2 x 2 and a positive resolution");
  }
  return [h = std::move(heights), origin_x, origin_y, resolution](double x, double y) {
    const double fx = std::clamp((x - origin_x) / resolution, 0.0, double(h.cols() - 1));
    const double fy = std::clamp((y - origin_y) / resolution, 0.0, double(h.rows() - 1));
    const auto ix = std::min<Eigen::Index>(static_cast<Eigen::Index>(fx), h.cols() - 2);
    const auto iy = std::min<Eigen::Index>(static_cast<Eigen::Index>(fy), h.rows() - 2);
    const double ax = fx - ix, ay = fy - iy;
    return (1 - ay) * ((1 - ax) * h(iy, ix) + ax * h(iy, ix + 1)) +
           ay * ((1 - ax) * h(iy + 1, ix) + ax * h(iy + 1, ix + 1));
  };
}

}  // namespace terp_costmap_layer
