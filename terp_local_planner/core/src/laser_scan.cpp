#include "terp_local_planner/laser_scan.h"

#include <algorithm>
#include <cmath>

namespace terp_local_planner {

std::vector<Eigen::Vector2d> planarScanPoints(const PlanarScan& scan,
                                              const std::vector<float>& ranges,
                                              const Eigen::Isometry3d& to_planning,
                                              double max_range) {
  std::vector<Eigen::Vector2d> out;
  const double lo = scan.range_min, hi = std::min(scan.range_max, max_range);
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment) ||
      !std::isfinite(lo) || !std::isfinite(hi)) {
    return out;
  }
  out.reserve(ranges.size());
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double r = ranges[i];
    if (!std::isfinite(r) || r < lo || r > hi) continue;
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const Eigen::Vector3d p = to_planning * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0);
    out.emplace_back(p.x(), p.y());
  }
  return out;
}

}  // namespace terp_local_planner
