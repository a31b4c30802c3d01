#include "terp_local_planner/obstacle_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "terp_local_planner/rollout.h"

namespace terp_local_planner {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The largest distance of a pose of `t` from `centre` [m]: no pose lies farther.
double reachFrom(const Trajectory& t, const Eigen::Vector2d& centre) {
  double reach = 0;
  for (const auto& pose : t.poses) reach = std::max(reach, (pose.head<2>() - centre).norm());
  return reach;
}

}  // namespace

double obstacleCost(double clear, double radius) {
  if (clear < radius) return kCollisionCost;
  return std::isinf(clear) ? 0.0 : 1.0 / std::max(clear, 1.0 / kCollisionCost);
}

double proximity(double obstacle_cost, double radius) {
  return obstacle_cost >= kCollisionCost ? 1.0 : std::min(1.0, obstacle_cost * radius);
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
  const double reach = reachFrom(t, centre_);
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

void MovingPoints::coverWithDiscs(const Eigen::Vector2d& c, double max_radius) {
  const std::size_t n = points.size();
  if (!(max_radius > 0) || n == 0) return;
  std::vector<double> to_centre(n);
  for (std::size_t i = 0; i < n; ++i) to_centre[i] = (points[i] - c).norm();
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](auto a, auto b) { return to_centre[a] < to_centre[b]; });
  std::vector<char> covered(n, 0);
  std::vector<Eigen::Vector2d> p, v;
  std::vector<double> r;
  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t i = order[a];
    if (covered[i]) continue;
    covered[i] = 1;
    double reach = radius(i);
    for (std::size_t b = a + 1; b < n; ++b) {
      const std::size_t j = order[b];
      if (covered[j] || velocities[j] != velocities[i]) continue;
      const double far = (points[j] - points[i]).norm() + radius(j);  // its disc's far edge
      if (far <= max_radius) {
        covered[j] = 1;
        reach = std::max(reach, far);
      }
    }
    p.push_back(points[i]);
    v.push_back(velocities[i]);
    r.push_back(reach);
  }
  points = std::move(p);
  velocities = std::move(v);
  radii = std::move(r);
  path_distance.clear();  // the order is no longer sortAround()'s
  sweep.clear();
}

void MovingPoints::sortAround(const Eigen::Vector2d& c, double h) {
  const std::size_t n = points.size();
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) {  // distance from c to the segment p + s v, s in [0, h]
    const Eigen::Vector2d step = h * velocities[i];
    const double len2 = step.squaredNorm();
    const double s = len2 > 0 ? std::clamp((c - points[i]).dot(step) / len2, 0.0, 1.0) : 0.0;
    d[i] = (points[i] + s * step - c).norm() - radius(i);
  }
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return d[a] < d[b]; });
  std::vector<Eigen::Vector2d> p(n), v(n);
  std::vector<double> r(radii.empty() ? 0 : n);
  path_distance.resize(n);
  sweep.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    p[k] = points[order[k]];
    v[k] = velocities[order[k]];
    if (!r.empty()) r[k] = radii[order[k]];
    path_distance[k] = d[order[k]];
    const Eigen::Vector2d grow = Eigen::Vector2d::Constant(radius(order[k]));
    sweep[k] = Eigen::AlignedBox2d(p[k].cwiseMin(p[k] + h * v[k]) - grow,
                                   p[k].cwiseMax(p[k] + h * v[k]) + grow);
  }
  points = std::move(p);
  velocities = std::move(v);
  radii = std::move(r);
  centre = c;
  horizon = h;
}

void MovingPoints::keepNearest(std::size_t n) {
  if (points.size() <= n) return;
  points.resize(n);
  velocities.resize(n);
  if (!radii.empty()) radii.resize(n);
  if (!path_distance.empty()) path_distance.resize(n);
  if (!sweep.empty()) sweep.resize(n);
}

namespace {

// Smallest distance [m] between pose k of `t` and disc i moved to time (k + 1) * dt, less its
// radius: poses-many distances.
double discClearance(const Trajectory& t, double dt, const MovingPoints& o, std::size_t i) {
  double near2 = kInf;
  for (std::size_t k = 0; k < t.poses.size(); ++k) {
    const double time = static_cast<double>(k + 1) * dt;
    near2 = std::min(near2,
                     (t.poses[k].head<2>() - o.points[i] - time * o.velocities[i]).squaredNorm());
  }
  return std::sqrt(near2) - o.radius(i);
}

}  // namespace

double predictedClearance(const Trajectory& t, double dt, const MovingPoints& o,
                          std::size_t* pairs) {
  const std::size_t n = o.points.size();
  const double duration = static_cast<double>(t.poses.size()) * dt;
  const bool sorted = o.path_distance.size() == n && o.sweep.size() == n && n > 0 &&
                      !t.poses.empty() && duration <= o.horizon * (1.0 + 1e-9);
  const auto count = [pairs](std::size_t work) {
    if (pairs != nullptr) *pairs += work;
  };
  double best = kInf;
  if (!sorted) {
    for (std::size_t i = 0; i < n; ++i) {
      count(t.poses.size());
      best = std::min(best, discClearance(t, dt, o, i));
    }
    return best;
  }
  // The disc whose path comes nearest the centre first: an upper bound of the result. Then
  // only the discs whose paths come closer than that to the reach of the poses (the path order
  // stops there), each with a lower bound of its clearance (by its path, or by the distance
  // between the box of the poses and the box it sweeps, whichever is larger; one test each),
  // visited in ascending bound until no farther one can come closer. Exact.
  count(t.poses.size());
  best = discClearance(t, dt, o, 0);
  const double reach = reachFrom(t, o.centre);
  Eigen::AlignedBox2d poses;
  for (const auto& pose : t.poses) poses.extend(Eigen::Vector2d(pose.head<2>()));
  std::vector<std::pair<double, std::size_t>> candidates;
  for (std::size_t i = 1; i < n; ++i) {
    const double by_path = o.path_distance[i] - reach;  // no pose comes closer to disc i
    if (best > 0 && by_path > 0 && by_path >= best) break;
    count(1);
    candidates.emplace_back(std::max(by_path, poses.exteriorDistance(o.sweep[i])), i);
  }
  std::sort(candidates.begin(), candidates.end());
  for (const auto& [bound, i] : candidates) {
    if (best > 0 && bound > 0 && bound >= best) break;
    count(t.poses.size());
    best = std::min(best, discClearance(t, dt, o, i));
  }
  return best;
}

std::vector<ObstacleFrame> makeObstacleFrames(
    const std::vector<std::vector<Eigen::Vector2d>>& frames, const Eigen::Vector2d& centre) {
  std::vector<ObstacleFrame> out;
  out.reserve(frames.size());
  for (const auto& f : frames) out.emplace_back(f, centre);
  return out;
}

MovingPoints trackObstacles(const std::vector<ObstacleFrame>& frames, const VelocityParams& p) {
  if (frames.empty()) return {};
  const int oldest = std::min(p.obstacle_frames, static_cast<int>(frames.size())) - 1;
  MovingPoints moving =
      estimateMotion(frames.front().points(), frames[oldest].points(), oldest * p.frame_period, p);
  // What does not move (walls, slopes, anything unmatched) is where the frames say it is: the
  // frames' clearance judges it. Only the moving points are predicted.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < moving.points.size(); ++i) {
    if (moving.velocities[i].isZero(0.0)) continue;
    moving.points[kept] = moving.points[i];
    moving.velocities[kept++] = moving.velocities[i];
  }
  moving.points.resize(kept);
  moving.velocities.resize(kept);
  moving.coverWithDiscs(frames.front().centre(), p.obstacle_cover_radius);
  // As long as the prediction's rollouts last (rollout() of prediction_time).
  moving.sortAround(frames.front().centre(), rolloutSteps(p.prediction_time, p.sim_dt) * p.sim_dt);
  if (p.max_predicted_discs > 0)
    moving.keepNearest(static_cast<std::size_t>(p.max_predicted_discs));
  return moving;
}

}  // namespace terp_local_planner
