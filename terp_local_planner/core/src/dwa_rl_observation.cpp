#include "terp_local_planner/dwa_rl_observation.h"

#include <algorithm>
#include <numeric>

namespace terp_local_planner {

std::vector<double> frameObstacleCosts(const Trajectory& t,
                                       const std::vector<ObstacleFrame>& obstacles, int frames,
                                       double robot_radius) {
  std::vector<double> out(static_cast<std::size_t>(frames), 0.0);
  for (int j = 0; j < frames && j < static_cast<int>(obstacles.size()); ++j) {
    out[j] = obstacleCost(obstacles[j].clearance(t), robot_radius);
  }
  return out;
}

DwaRlObservation buildDwaRlObservation(const std::vector<std::pair<double, double>>& samples,
                                       const std::vector<TrajectoryScore>& scores,
                                       const std::vector<std::vector<double>>& obstacle_costs,
                                       const std::vector<double>& predicted, int frames,
                                       double robot_radius) {
  const int n = static_cast<int>(samples.size());
  DwaRlObservation o;
  o.samples = n;
  o.frames = frames;
  o.order.resize(n);
  std::iota(o.order.begin(), o.order.end(), 0);
  std::stable_sort(o.order.begin(), o.order.end(),
                   [&](int a, int b) { return scores[a].total < scores[b].total; });
  const auto by_goal = [](const TrajectoryScore& a, const TrajectoryScore& b) {
    return a.goal_cost < b.goal_cost;
  };
  const double max_goal =
      n == 0 ? 0.0 : std::max_element(scores.begin(), scores.end(), by_goal)->goal_cost;
  o.data.assign(static_cast<std::size_t>(n) * frames * kObservationFeatures, 0.f);
  o.feasible.resize(n);
  o.total.resize(n);
  for (int row = 0; row < n; ++row) {
    const int i = o.order[row];
    o.feasible[row] = scores[i].feasible;
    o.total[row] = scores[i].total;
    for (int j = 0; j < frames; ++j) {
      float* cell = &o.data[(static_cast<std::size_t>(row) * frames + j) * kObservationFeatures];
      cell[0] = static_cast<float>(samples[i].first);
      cell[1] = static_cast<float>(samples[i].second);
      cell[2] = static_cast<float>(proximity(obstacle_costs[i][j], robot_radius));
      cell[3] = max_goal > 0 ? static_cast<float>(scores[i].goal_cost / max_goal) : 0.f;
      cell[4] = static_cast<float>(predicted[i]);
    }
  }
  return o;
}

}  // namespace terp_local_planner
