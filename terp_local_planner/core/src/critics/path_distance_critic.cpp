#include "terp_local_planner/critics/path_distance_critic.h"

#include <algorithm>

namespace terp_local_planner {

double PathDistanceCritic::score(const Trajectory& t, const CriticContext& c) const {
  if (c.path.empty()) return 0.0;
  const Eigen::Vector2d e = t.end();
  double best = (e - c.path.front()).norm();
  for (std::size_t i = 1; i < c.path.size(); ++i) {
    const Eigen::Vector2d a = c.path[i - 1], ab = c.path[i] - a;
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0 ? std::clamp((e - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (e - (a + u * ab)).norm());
  }
  return best;
}

}  // namespace terp_local_planner
