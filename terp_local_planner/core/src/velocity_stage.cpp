#include "terp_local_planner/velocity_stage.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace terp_local_planner {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kCollisionCost = 100.0;  // obstacle cost inside the robot radius [1/m]

Eigen::Vector2d endOf(const Trajectory& t) {
  return t.poses.empty() ? Eigen::Vector2d::Zero() : Eigen::Vector2d(t.poses.back().head<2>());
}

double obstacleCost(double clear, double radius) {
  if (clear < radius) return kCollisionCost;
  return std::isinf(clear) ? 0.0 : 1.0 / std::max(clear, 1.0 / kCollisionCost);
}

// The observation's obstacle value: robot_radius / clearance, 1 at or inside the robot radius,
// 0 for no obstacle. A fixed scale keeps absolute distance visible to a policy; dividing by the
// matrix maximum (the authors' choice) drops it whenever any sample collides (cost 100).
double proximity(double obstacle_cost, double radius) {
  return obstacle_cost >= kCollisionCost ? 1.0 : std::min(1.0, obstacle_cost * radius);
}

VelocityCommand stop(VelocityStatus status, const std::string& why) {
  VelocityCommand c;
  c.status = status;
  c.message = why;
  return c;
}

}  // namespace

void VelocityParams::validate() const {
  terp_costmap_layer::checkRanges(*this);
  if (min_v > max_v) {
    throw ParameterError("parameter 'min_v' = " + std::to_string(min_v) +
                         ": must not exceed max_v = " + std::to_string(max_v));
  }
  if (sim_dt > sim_time) {
    throw ParameterError("parameter 'sim_dt' = " + std::to_string(sim_dt) +
                         ": must not exceed sim_time = " + std::to_string(sim_time));
  }
  if (sim_dt > prediction_time) {
    throw ParameterError("parameter 'sim_dt' = " + std::to_string(sim_dt) +
                         ": must not exceed prediction_time = " + std::to_string(prediction_time));
  }
}

bool RobotState::isFinite() const {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(yaw) && std::isfinite(v) &&
         std::isfinite(omega);
}

CellMapping CellMapping::headingAligned(int n, double resolution, double x, double y, double yaw) {
  const Eigen::Vector2d ahead(std::cos(yaw), std::sin(yaw)), left(-std::sin(yaw), std::cos(yaw));
  CellMapping m;
  m.origin = Eigen::Vector2d(x, y) + (n / 2) * resolution * (ahead + left);
  m.row_step = -resolution * ahead;
  m.col_step = -resolution * left;
  return m;
}

CellMapping CellMapping::worldAligned(double origin_x, double origin_y, double resolution) {
  CellMapping m;
  m.origin = {origin_x + resolution / 2, origin_y + resolution / 2};
  m.row_step = {0.0, resolution};
  m.col_step = {resolution, 0.0};
  return m;
}

Eigen::Vector2d CellMapping::cellCoordinates(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d d = p - origin;
  return {d.dot(row_step) / row_step.squaredNorm(), d.dot(col_step) / col_step.squaredNorm()};
}

Cell CellMapping::cellOf(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d rc = cellCoordinates(p);
  return {static_cast<int>(std::lround(rc.x())), static_cast<int>(std::lround(rc.y()))};
}

Eigen::Vector2d CellMapping::centreOf(const Cell& c) const {
  return origin + c.row * row_step + c.col * col_step;
}

std::vector<std::pair<double, double>> dynamicWindowSamples(double v, double omega,
                                                            const VelocityParams& p) {
  const double v_lo = std::clamp(v - p.acc_v * p.control_period, p.min_v, p.max_v);
  const double v_hi = std::clamp(v + p.acc_v * p.control_period, p.min_v, p.max_v);
  const double w_lo = std::clamp(omega - p.acc_omega * p.control_period, -p.max_omega, p.max_omega);
  const double w_hi = std::clamp(omega + p.acc_omega * p.control_period, -p.max_omega, p.max_omega);
  std::vector<std::pair<double, double>> out;
  out.reserve(static_cast<std::size_t>(p.numSamples()));
  for (int i = 0; i < p.v_samples; ++i) {
    const double sv = v_lo + (v_hi - v_lo) * i / (p.v_samples - 1);
    for (int j = 0; j < p.omega_samples; ++j) {
      out.emplace_back(sv, w_lo + (w_hi - w_lo) * j / (p.omega_samples - 1));
    }
  }
  return out;
}

Trajectory rollout(const RobotState& s, double v, double omega, const VelocityParams& p) {
  Trajectory t;
  t.v = v;
  t.omega = omega;
  const int steps = static_cast<int>(std::lround(p.sim_time / p.sim_dt));
  t.poses.reserve(static_cast<std::size_t>(steps));
  double x = s.x, y = s.y, yaw = s.yaw;
  for (int k = 0; k < steps; ++k) {
    // Exact integration of a constant-curvature arc over one step.
    if (std::abs(omega) < 1e-9) {
      x += v * p.sim_dt * std::cos(yaw);
      y += v * p.sim_dt * std::sin(yaw);
    } else {
      const double next = yaw + omega * p.sim_dt;
      x += v / omega * (std::sin(next) - std::sin(yaw));
      y += v / omega * (std::cos(yaw) - std::cos(next));
      yaw = next;
    }
    t.poses.emplace_back(x, y, yaw);
  }
  return t;
}

ObstacleFrame::ObstacleFrame(const std::vector<Eigen::Vector2d>& points,
                             const Eigen::Vector2d& centre)
    : centre_(centre) {
  std::vector<std::pair<double, Eigen::Vector2d>> sorted;
  sorted.reserve(points.size());
  for (const auto& p : points) sorted.emplace_back((p - centre).norm(), p);
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [d, p] : sorted) {
    distance_.push_back(d);
    points_.push_back(p);
  }
}

double ObstacleFrame::clearance(const Trajectory& t) const {
  double reach = 0;  // every pose lies within `reach` of the centre
  for (const auto& pose : t.poses) reach = std::max(reach, (pose.head<2>() - centre_).norm());
  double best2 = kInf;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const double lower = distance_[i] - reach;  // no pose is closer to point i than this
    if (lower > 0 && lower * lower >= best2) break;
    for (const auto& pose : t.poses) {
      best2 = std::min(best2, (pose.head<2>() - points_[i]).squaredNorm());
    }
  }
  return std::sqrt(best2);
}

namespace {

struct Cluster {
  std::vector<int> members;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  double size = 0;  // bounding-box diagonal [m]
};

// Single-linkage clusters: points closer than `gap` (directly or through others) share one.
std::vector<Cluster> clusters(const std::vector<Eigen::Vector2d>& points, double gap) {
  const int n = static_cast<int>(points.size());
  std::vector<int> label(n, -1);
  std::vector<Cluster> out;
  const double gap2 = gap * gap;
  for (int seed = 0; seed < n; ++seed) {
    if (label[seed] >= 0) continue;
    Cluster c;
    label[seed] = static_cast<int>(out.size());
    c.members.push_back(seed);
    for (std::size_t k = 0; k < c.members.size(); ++k) {  // breadth-first over neighbours
      const Eigen::Vector2d& p = points[c.members[k]];
      for (int j = 0; j < n; ++j) {
        if (label[j] < 0 && (points[j] - p).squaredNorm() < gap2) {
          label[j] = label[seed];
          c.members.push_back(j);
        }
      }
    }
    Eigen::Vector2d lo = points[seed], hi = points[seed];
    for (const int m : c.members) {
      c.centroid += points[m];
      lo = lo.cwiseMin(points[m]);
      hi = hi.cwiseMax(points[m]);
    }
    c.centroid /= static_cast<double>(c.members.size());
    c.size = (hi - lo).norm();
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

MovingPoints estimateMotion(const std::vector<Eigen::Vector2d>& newest,
                            const std::vector<Eigen::Vector2d>& older, double age,
                            const VelocityParams& p) {
  MovingPoints out;
  out.points = newest;
  out.velocities.assign(newest.size(), Eigen::Vector2d::Zero());
  if (!(age > 0) || older.empty()) return out;
  const std::vector<Cluster> before = clusters(older, p.cluster_gap);
  const double reach = p.max_obstacle_speed * age + p.cluster_gap;
  for (const Cluster& c : clusters(newest, p.cluster_gap)) {
    if (c.size > p.max_obstacle_size) continue;
    const Cluster* match = nullptr;
    double best = reach;
    for (const Cluster& b : before) {
      const double d = (b.centroid - c.centroid).norm();
      if (b.size <= p.max_obstacle_size && d <= best) {
        best = d;
        match = &b;
      }
    }
    if (match == nullptr) continue;
    const Eigen::Vector2d velocity = (c.centroid - match->centroid) / age;
    for (const int m : c.members) out.velocities[m] = velocity;
  }
  return out;
}

double predictedClearance(const Trajectory& t, double dt, const MovingPoints& o) {
  double best2 = kInf;
  for (std::size_t k = 0; k < t.poses.size(); ++k) {
    const double time = static_cast<double>(k + 1) * dt;
    const Eigen::Vector2d pose = t.poses[k].head<2>();
    for (std::size_t i = 0; i < o.points.size(); ++i) {
      best2 = std::min(best2, (pose - o.points[i] - time * o.velocities[i]).squaredNorm());
    }
  }
  return std::sqrt(best2);
}

std::vector<ObstacleFrame> makeObstacleFrames(
    const std::vector<std::vector<Eigen::Vector2d>>& frames, const Eigen::Vector2d& centre) {
  std::vector<ObstacleFrame> out;
  out.reserve(frames.size());
  for (const auto& f : frames) out.emplace_back(f, centre);
  return out;
}

double GoalDistanceCritic::score(const Trajectory& t, const CriticContext& c) const {
  return (endOf(t) - c.waypoint).norm();
}

double PathDistanceCritic::score(const Trajectory& t, const CriticContext& c) const {
  if (c.path.empty()) return 0.0;
  const Eigen::Vector2d e = endOf(t);
  double best = (e - c.path.front()).norm();
  for (std::size_t i = 1; i < c.path.size(); ++i) {
    const Eigen::Vector2d a = c.path[i - 1], ab = c.path[i] - a;
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0 ? std::clamp((e - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (e - (a + u * ab)).norm());
  }
  return best;
}

double TerrainCostCritic::score(const Trajectory& t, const CriticContext& c) const {
  if (t.poses.empty()) return 0.0;
  // Cell offsets of the robot's footprint, a disc of robot_radius around each pose.
  const double res = c.map.mapping.row_step.norm();
  const int reach = static_cast<int>(std::ceil(c.robot_radius / res));
  std::vector<Eigen::Vector2d> footprint;
  for (int i = -reach; i <= reach; ++i) {
    for (int j = -reach; j <= reach; ++j) {
      const Eigen::Vector2d d = i * c.map.mapping.row_step + j * c.map.mapping.col_step;
      if (d.norm() <= c.robot_radius) footprint.push_back(d);
    }
  }
  double sum = 0;
  for (const auto& pose : t.poses) {
    const Cell centre = c.map.mapping.cellOf(pose.head<2>());
    if (!c.map.contains(centre)) return -1.0;
    for (const Eigen::Vector2d& d : footprint) {
      const Cell cell = c.map.mapping.cellOf(pose.head<2>() + d);
      if (c.map.contains(cell) && (*c.map.lethal)(cell.row, cell.col)) return -1.0;
    }
    sum += (*c.map.cost)(centre.row, centre.col) / 100.0;
  }
  return sum / static_cast<double>(t.poses.size());
}

double ObstacleCritic::score(const Trajectory& t, const CriticContext& c) const {
  if (c.obstacles.empty()) return 0.0;
  const double clear = c.obstacles.front().clearance(t);
  return clear < c.robot_radius ? -1.0 : obstacleCost(clear, c.robot_radius);
}

int ClassicDwaPolicy::choose(const DwaRlObservation& o) {
  return executedRow(o.feasible, -1);
}

int executedRow(const std::vector<char>& feasible, int row) {
  if (row >= 0 && row < static_cast<int>(feasible.size()) && feasible[row]) return row;
  const auto first = std::find(feasible.begin(), feasible.end(), char{1});  // the classic row
  return first == feasible.end() ? -1 : static_cast<int>(first - feasible.begin());
}

const char* toString(VelocityStatus status) {
  switch (status) {
    case VelocityStatus::kOk:
      return "ok";
    case VelocityStatus::kNoFeasibleSample:
      return "no_feasible_sample";
    case VelocityStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

VelocityStage::VelocityStage(const VelocityParams& params, std::unique_ptr<VelocityPolicy> policy)
    : params_(params),
      policy_(policy ? std::move(policy) : std::make_unique<ClassicDwaPolicy>()),
      goal_(params.goal_scale),
      path_(params.path_scale),
      terrain_(params.terrain_scale),
      obstacle_(params.obstacle_scale) {
  params_.validate();
}

VelocityCommand VelocityStage::compute(const RobotState& state, const CriticContext& context) {
  if (!state.isFinite())
    return stop(VelocityStatus::kInvalidInput, "the robot state is not finite");
  if (!context.waypoint.allFinite()) {
    return stop(VelocityStatus::kInvalidInput, "the waypoint is not finite");
  }
  const CostMapView& map = context.map;
  if (map.cost == nullptr || map.lethal == nullptr || map.cost->size() == 0 ||
      map.lethal->rows() != map.cost->rows() || map.lethal->cols() != map.cost->cols()) {
    return stop(VelocityStatus::kInvalidInput, "the cost-map is empty or its mask mismatched");
  }
  if (!map.contains(map.mapping.cellOf({state.x, state.y}))) {
    return stop(VelocityStatus::kInvalidInput, "the robot lies outside the cost-map");
  }

  const int frames = params_.obstacle_frames;
  const auto samples = dynamicWindowSamples(state.v, state.omega, params_);
  MovingPoints moving;  // the newest frame, moving as between it and the oldest frame used
  if (!context.obstacles.empty()) {
    const int oldest = std::min(frames, static_cast<int>(context.obstacles.size())) - 1;
    moving = estimateMotion(context.obstacles.front().points(), context.obstacles[oldest].points(),
                            oldest * params_.frame_period, params_);
  }
  VelocityParams ahead = params_;  // the rollouts of the prediction: prediction_time long
  ahead.sim_time = params_.prediction_time;
  std::vector<double> predicted(samples.size(), 0.0);  // 0: no obstacle point to predict
  const int n = static_cast<int>(samples.size());
  VelocityCommand cmd;
  cmd.trajectories.reserve(samples.size());
  std::vector<double> goal_cost(n), total(n);
  std::vector<char> feasible(n);
  Eigen::MatrixXd obstacle(n, frames);
  for (int i = 0; i < n; ++i) {
    cmd.trajectories.push_back(rollout(state, samples[i].first, samples[i].second, params_));
    const Trajectory& t = cmd.trajectories.back();
    const double terrain = terrain_.score(t, context);
    const double newest = obstacle_.score(t, context);
    feasible[i] = terrain >= 0 && newest >= 0;
    goal_cost[i] = goal_.scale() * goal_.score(t, context) +
                   path_.scale() * path_.score(t, context) +
                   terrain_.scale() * (terrain >= 0 ? terrain : 1.0);
    for (int j = 0; j < frames; ++j) {
      obstacle(i, j) = j < static_cast<int>(context.obstacles.size())
                           ? obstacleCost(context.obstacles[j].clearance(t), context.robot_radius)
                           : 0.0;
    }
    total[i] = goal_cost[i] + obstacle_.scale() * obstacle(i, 0);
    if (!moving.points.empty()) {  // without points the longer rollout is not needed
      const double clear = predictedClearance(
          rollout(state, samples[i].first, samples[i].second, ahead), params_.sim_dt, moving);
      predicted[i] = proximity(obstacleCost(clear, context.robot_radius), context.robot_radius);
    }
  }

  DwaRlObservation& o = cmd.observation;
  o.samples = n;
  o.frames = frames;
  o.order.resize(n);
  std::iota(o.order.begin(), o.order.end(), 0);
  std::stable_sort(o.order.begin(), o.order.end(),
                   [&](int a, int b) { return total[a] < total[b]; });
  const double max_goal = *std::max_element(goal_cost.begin(), goal_cost.end());
  o.data.assign(static_cast<std::size_t>(n) * frames * kObservationFeatures, 0.f);
  o.feasible.resize(n);
  o.total.resize(n);
  for (int row = 0; row < n; ++row) {
    const int i = o.order[row];
    o.feasible[row] = feasible[i];
    o.total[row] = total[i];
    for (int j = 0; j < frames; ++j) {
      float* cell = &o.data[(static_cast<std::size_t>(row) * frames + j) * kObservationFeatures];
      cell[0] = static_cast<float>(samples[i].first);
      cell[1] = static_cast<float>(samples[i].second);
      cell[2] = static_cast<float>(proximity(obstacle(i, j), context.robot_radius));
      cell[3] = max_goal > 0 ? static_cast<float>(goal_cost[i] / max_goal) : 0.f;
      cell[4] = static_cast<float>(predicted[i]);
    }
  }

  if (std::none_of(feasible.begin(), feasible.end(), [](char f) { return f != 0; })) {
    cmd.status = VelocityStatus::kNoFeasibleSample;
    cmd.message = "every sample of the dynamic window collides or enters lethal terrain";
    return cmd;
  }
  const int chosen = policy_->choose(o);
  const int row = executedRow(o.feasible, chosen);
  if (row != chosen)
    cmd.message = "the policy chose an infeasible row; the classic choice was used";
  cmd.status = VelocityStatus::kOk;
  cmd.sample = o.order[row];
  cmd.v = samples[cmd.sample].first;
  cmd.omega = samples[cmd.sample].second;
  return cmd;
}

}  // namespace terp_local_planner
