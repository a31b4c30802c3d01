// The DWA-RL observation (Patel et al., ICRA 2021), built once here for the planner and the
// training env.
#pragma once

#include <utility>
#include <vector>

#include "terp_local_planner/obstacle_tracker.h"
#include "terp_local_planner/trajectory_scorer.h"

namespace terp_local_planner {

/// Values per (row, frame) of the DWA-RL observation.
constexpr int kObservationFeatures = 5;

/// For each sample i and obstacle frame j (newest first), the 5 values
///   (v_i, omega_i, proximity_ij, goal_cost_i / max_i goal_cost, predicted_i),
/// with proximity = min(1, robot_radius / clearance) against frame j (1 when closer than the
/// robot radius, 0 for a missing or empty frame) and goal_cost the weighted non-obstacle critics
/// (TrajectoryScore::goal_cost); rows sorted by the newest frame's total cost
/// (TrajectoryScore::total), ascending, ties by sample index. Deviation: the authors divide the
/// obstacle matrix by its maximum, which hides how close obstacles are whenever one sample
/// collides; proximity keeps that on a fixed scale. A goal column whose maximum is 0 is left at 0.
///
/// predicted_i (our addition, the same in every frame, as v, omega and the goal cost are) is the
/// proximity of sample i rolled out for prediction_time to the newest frame's points moving as
/// trackObstacles() finds. Why: a clearance between a whole rollout and a past frame says where
/// an obstacle was, not where it will be when the robot gets there; learners given only the k
/// frames did not anticipate crossing obstacles (models/dwa_rl_card.md).
struct DwaRlObservation {
  int samples = 0;
  int frames = 0;
  std::vector<float> data;     ///< samples x frames x kObservationFeatures, row-major
  std::vector<int> order;      ///< order[row] = index of the sample in that row
  std::vector<char> feasible;  ///< per row (sorted order): every critic >= 0
  std::vector<double> total;   ///< per row: the classic DWA total cost (lower is better)
  float at(int row, int frame, int k) const {
    return data[(row * frames + frame) * kObservationFeatures + k];
  }
};

/// obstacleCost() of trajectory `t` against each of the first `frames` obstacle frames (0 for a
/// frame that is missing) [1/m].
std::vector<double> frameObstacleCosts(const Trajectory& t,
                                       const std::vector<ObstacleFrame>& obstacles, int frames,
                                       double robot_radius);

/// The observation of `samples` (dynamic-window order, [m/s, rad/s]) from each sample's scores,
/// frame obstacle costs (frameObstacleCosts()) and predicted proximity, all indexed like
/// `samples`.
DwaRlObservation buildDwaRlObservation(const std::vector<std::pair<double, double>>& samples,
                                       const std::vector<TrajectoryScore>& scores,
                                       const std::vector<std::vector<double>>& obstacle_costs,
                                       const std::vector<double>& predicted, int frames,
                                       double robot_radius);

}  // namespace terp_local_planner
