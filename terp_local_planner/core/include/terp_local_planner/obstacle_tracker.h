// Obstacle points over time: the k past frames the DWA-RL observation compares each rollout
// with, their clearance to a trajectory, and the obstacles' motion estimated between frames.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "terp_local_planner/params.h"
#include "terp_local_planner/trajectory.h"

namespace terp_local_planner {

/// The obstacle cost of a rollout closer than the robot radius to a point [1/m].
constexpr double kCollisionCost = 100.0;

/// The obstacle cost of a clearance [m]: 1 / clearance [1/m], kCollisionCost inside `radius`
/// [m], 0 without obstacles (clearance +inf).
double obstacleCost(double clearance, double radius);

/// The DWA-RL observation's obstacle value of an obstacle cost: radius / clearance, 1 at or
/// inside the robot radius, 0 for no obstacle. A fixed scale keeps absolute distance visible to a
/// policy; dividing by the matrix maximum (the authors' choice) drops it whenever any sample
/// collides.
double proximity(double obstacle_cost, double radius);

/// One frame of obstacle points [m], sorted by distance to a centre (normally the robot) so that
/// clearance() can stop early; the result is exact whatever the centre.
class ObstacleFrame {
 public:
  ObstacleFrame() = default;
  ObstacleFrame(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre);
  /// Smallest distance [m] between the trajectory's poses and the points (+inf if none).
  double clearance(const Trajectory& t) const;
  std::size_t size() const { return points_.size(); }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  const Eigen::Vector2d& centre() const { return centre_; }

 private:
  Eigen::Vector2d centre_ = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> points_;  ///< ascending distance to centre_
  std::vector<double> distance_;
};

/// Frames of raw points, newest first, sorted around `centre`.
std::vector<ObstacleFrame> makeObstacleFrames(
    const std::vector<std::vector<Eigen::Vector2d>>& frames, const Eigen::Vector2d& centre);

/// Obstacle points with a velocity each [m, m/s], predicted to move at constant velocity. A
/// point may stand for a disc: `radii` (empty: all 0) holds each one's radius [m].
struct MovingPoints {
  std::vector<Eigen::Vector2d> points;
  std::vector<Eigen::Vector2d> velocities;
  std::vector<double> radii;
  /// Set by sortAround(): how close each disc's path over [0, horizon] s comes to `centre`
  /// [m] (to its edge), ascending, the other vectors in the same order; empty when not sorted.
  std::vector<double> path_distance;
  /// Set by sortAround(): the box each disc sweeps over [0, horizon] s, grown by its radius
  /// (predictedClearance() skips a disc whose box lies farther from the trajectory's box than
  /// the best clearance so far).
  std::vector<Eigen::AlignedBox2d> sweep;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double horizon = 0.0;  ///< [s]

  double radius(std::size_t i) const { return radii.empty() ? 0.0 : radii[i]; }

  /// Replaces the points by discs of radius at most `max_radius` [m] that cover them: taken
  /// nearest to `centre` first, each uncovered point becomes a disc's centre, and takes the
  /// uncovered points of the same velocity within max_radius; the disc's radius is the farthest
  /// of them. Every point lies in a disc of its own velocity, so the clearance to the discs is
  /// at most the clearance to the points, and at least that less max_radius. A cylinder's
  /// dozens of laser hits become a few discs. `max_radius` 0 leaves the points as they are.
  void coverWithDiscs(const Eigen::Vector2d& centre, double max_radius);

  /// Orders the discs by how close their paths over [0, `horizon`] s come to `centre`, so that
  /// predictedClearance() can stop early on trajectories no longer than `horizon`; its result
  /// stays exact.
  void sortAround(const Eigen::Vector2d& centre, double horizon);

  /// Keeps the first `n` discs (after sortAround(): those whose paths come nearest the centre).
  void keepNearest(std::size_t n);
};

/// The newest frame's points, each with the velocity of its obstacle: both frames are split
/// into clusters (single linkage, gaps under cluster_gap), and a newest cluster no larger than
/// max_obstacle_size (its bounding-box diagonal) takes the displacement of the nearest older
/// cluster centroid within max_obstacle_speed * age + cluster_gap, divided by `age` [s] (the
/// time between the two frames). Unmatched and larger clusters get zero velocity.
MovingPoints estimateMotion(const std::vector<Eigen::Vector2d>& newest,
                            const std::vector<Eigen::Vector2d>& older, double age,
                            const VelocityParams& params);

/// The newest of `frames` (newest first) moving as estimateMotion() finds between it and the
/// oldest of the first obstacle_frames frames, frame_period apart, covered by discs of
/// obstacle_cover_radius (MovingPoints::coverWithDiscs) and sorted around the frames' centre
/// for prediction_time (MovingPoints::sortAround), at most max_predicted_discs of them
/// (MovingPoints::keepNearest). Empty without frames.
MovingPoints trackObstacles(const std::vector<ObstacleFrame>& frames, const VelocityParams& params);

/// Smallest distance [m] between pose k of `t` (at time (k + 1) * dt [s]) and every point
/// moved to that time, less the point's disc radius (+inf if none). Points sorted around a centre
/// for at least the trajectory's duration are visited nearest path first, and the search stops
/// once no farther one can come closer (a pose lies within its distance to the centre, a point's
/// path within its path_distance); a point whose swept box lies no nearer to the box of the
/// trajectory's poses than the best so far is skipped after that one test. Otherwise every point
/// is compared with every pose. The result is exact either way. `pairs`, if given, grows by the
/// work done: the (pose, point) distances computed, and one for each box test.
double predictedClearance(const Trajectory& t, double dt, const MovingPoints& obstacles,
                          std::size_t* pairs = nullptr);

}  // namespace terp_local_planner
