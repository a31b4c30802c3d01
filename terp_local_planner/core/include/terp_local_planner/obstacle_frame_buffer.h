// The obstacle frames the velocity stage reads (newest first, one per frame_period), kept from
// scans that arrive at the sensor's own rate: what a ROS adapter fills from a LaserScan or the
// obstacle points of a PointCloud2, already in the planning frame.
#pragma once

#include <cstddef>
#include <deque>
#include <vector>

#include <Eigen/Core>

namespace terp_local_planner {

/// Call order: construct, then any interleaving of add() and frames(). Not thread-safe.
///
/// A scan becomes a frame when it is at least frame_period newer than the newest frame (faster
/// scans in between are skipped, counted in skipped()), so frame j is about j frame_periods old,
/// as in training, where one frame is taken per control period. frames(now) returns nothing once
/// the newest frame is older than max_age: stale scans stop feeding the stage, they do not
/// freeze old obstacles in place. A gap longer than max_age between two frames also ends the
/// history there (the older ones would read as a jump in the obstacles' motion).
class ObstacleFrameBuffer {
 public:
  /// `frames` >= 1 kept, `frame_period` > 0 [s], `max_age` > 0 [s]; std::invalid_argument
  /// otherwise.
  ObstacleFrameBuffer(int frames, double frame_period, double max_age);

  /// Offers the obstacle points of one scan taken at `stamp` [s]. Non-finite points are dropped.
  /// Returns false, keeping nothing, for a non-finite stamp or one older than the newest frame
  /// (out of order); a scan within frame_period of the newest frame is skipped (returns true).
  bool add(double stamp, const std::vector<Eigen::Vector2d>& points);

  /// The frames at time `now` [s], newest first (at most `frames`); empty when stale().
  std::vector<std::vector<Eigen::Vector2d>> frames(double now) const;
  /// Whether the newest frame is older than max_age at `now` (or there is none).
  bool stale(double now) const;
  /// Stamp of the newest frame [s]; NaN when there is none.
  double newestStamp() const;

  void clear();
  std::size_t skipped() const { return skipped_; }
  std::size_t refused() const { return refused_; }

 private:
  struct Frame {
    double stamp;
    std::vector<Eigen::Vector2d> points;
  };
  int frames_;
  double frame_period_, max_age_;
  std::deque<Frame> kept_;  // newest first
  std::size_t skipped_ = 0, refused_ = 0;
};

}  // namespace terp_local_planner
