#include "terp_local_planner/ground_hits.h"

#include <algorithm>
#include <cmath>

namespace terp_local_planner {

bool groundExplainsHit(const Eigen::Vector2d& point, const Eigen::Vector2d& robot,
                       const CostMapView& map, const VelocityParams& p) {
  if (!(p.ground_hit_height > 0) || map.elevation == nullptr) return false;
  const Grid& e = *map.elevation;
  const Cell hit = map.mapping.cellOf(point);
  if (!map.contains(hit)) return false;
  if (e(hit.row, hit.col) < p.ground_hit_height - p.ground_hit_tolerance) return false;
  // Walk the beam in steps of half a cell; each new cell's E against the previous cell's.
  const Eigen::Vector2d d = point - robot;
  const double step = 0.5 * map.mapping.resolution();
  const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / step)));
  Cell previous = map.mapping.cellOf(robot);
  if (!map.contains(previous)) return false;
  for (int i = 1; i <= n; ++i) {
    const Cell c = map.mapping.cellOf(robot + d * (static_cast<double>(i) / n));
    if (c == previous) continue;
    if (!map.contains(c)) return false;
    if (e(c.row, c.col) - e(previous.row, previous.col) > p.ground_max_rise) return false;
    previous = c;
  }
  return true;
}

std::vector<std::vector<Eigen::Vector2d>> dropGroundHits(
    const std::vector<std::vector<Eigen::Vector2d>>& frames, const Eigen::Vector2d& robot,
    const CostMapView& map, const VelocityParams& p, std::size_t* dropped) {
  if (!(p.ground_hit_height > 0) || map.elevation == nullptr) return frames;
  std::vector<std::vector<Eigen::Vector2d>> out;
  out.reserve(frames.size());
  for (const auto& frame : frames) {
    out.emplace_back();
    out.back().reserve(frame.size());
    for (const auto& point : frame) {
      if (!groundExplainsHit(point, robot, map, p)) {
        out.back().push_back(point);
      } else if (dropped != nullptr) {
        ++*dropped;
      }
    }
  }
  return out;
}

}  // namespace terp_local_planner
