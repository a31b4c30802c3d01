#include "terp_local_planner/obstacle_frame_buffer.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace terp_local_planner {

ObstacleFrameBuffer::ObstacleFrameBuffer(int frames, double frame_period, double max_age)
    : frames_(frames), frame_period_(frame_period), max_age_(max_age) {
  if (frames < 1 || !(frame_period > 0) || !std::isfinite(frame_period) || !(max_age > 0) ||
      !std::isfinite(max_age)) {
    throw std::invalid_argument(
        "ObstacleFrameBuffer: need frames >= 1, frame_period > 0 s and max_age > 0 s, got " +
        std::to_string(frames) + ", " + std::to_string(frame_period) + ", " +
        std::to_string(max_age));
  }
}

bool ObstacleFrameBuffer::add(double stamp, const std::vector<Eigen::Vector2d>& points) {
  if (!std::isfinite(stamp) || (!kept_.empty() && stamp < kept_.front().stamp)) {
    ++refused_;
    return false;
  }
  // A small tolerance, so that scans exactly one period apart are not skipped by rounding.
  if (!kept_.empty() && stamp - kept_.front().stamp < frame_period_ * (1.0 - 1e-6)) {
    ++skipped_;
    return true;
  }
  Frame frame{stamp, {}};
  frame.points.reserve(points.size());
  for (const Eigen::Vector2d& p : points) {
    if (p.allFinite()) frame.points.push_back(p);
  }
  if (!kept_.empty() && stamp - kept_.front().stamp > max_age_) kept_.clear();  // a gap
  kept_.push_front(std::move(frame));
  while (static_cast<int>(kept_.size()) > frames_) kept_.pop_back();
  return true;
}

std::vector<std::vector<Eigen::Vector2d>> ObstacleFrameBuffer::frames(double now) const {
  std::vector<std::vector<Eigen::Vector2d>> out;
  if (stale(now)) return out;
  out.reserve(kept_.size());
  for (const Frame& f : kept_) out.push_back(f.points);
  return out;
}

bool ObstacleFrameBuffer::stale(double now) const {
  return kept_.empty() || !std::isfinite(now) || now - kept_.front().stamp > max_age_;
}

double ObstacleFrameBuffer::newestStamp() const {
  return kept_.empty() ? std::numeric_limits<double>::quiet_NaN() : kept_.front().stamp;
}

void ObstacleFrameBuffer::clear() {
  kept_.clear();
}

}  // namespace terp_local_planner
