#include "terp_local_planner/kinematic_husky.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace terp_local_planner {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("KinematicHuskyParams: " + what);
}

/// Distance [m] from p to the axis-aligned rectangle |x| <= hx, |y| <= hy (0 inside).
double distanceToBox(const Eigen::Vector2d& p, double hx, double hy) {
  const double dx = std::max(std::abs(p.x()) - hx, 0.0), dy = std::max(std::abs(p.y()) - hy, 0.0);
  return std::hypot(dx, dy);
}

/// The height at sample coordinates (u, w) [samples] inside the grid, bilinear between the four
/// samples around it (the last row and column read the cell before them, at fraction 1).
inline double bilinear(const TerrainSampler::Heights& h, double u, double w) {
  const Eigen::Index j = std::min<Eigen::Index>(static_cast<Eigen::Index>(u), h.cols() - 2);
  const Eigen::Index i = std::min<Eigen::Index>(static_cast<Eigen::Index>(w), h.rows() - 2);
  const double fu = u - j, fw = w - i;
  const double* p = h.data() + i * h.cols() + j;
  const double near = p[0] + fu * (p[1] - p[0]);
  const double far = p[h.cols()] + fu * (p[h.cols() + 1] - p[h.cols()]);
  return near + fw * (far - near);
}

}  // namespace

void KinematicHuskyParams::validate() const {
  require(std::isfinite(max_v) && max_v >= 0, "max_v must be >= 0 m/s");
  require(std::isfinite(max_omega) && max_omega >= 0, "max_omega must be >= 0 rad/s");
  require(std::isfinite(control_dt) && control_dt > 0, "control_dt must be > 0 s");
  require(std::isfinite(lateral_friction) && lateral_friction >= 0,
          "lateral_friction must be >= 0");
  require(std::isfinite(slip_gain) && slip_gain >= 0, "slip_gain must be >= 0 m/s");
  require(substeps >= 1, "substeps must be >= 1");
  require(body.wheel_radius >= 0, "wheel_radius must be >= 0 m (0: point contacts)");
  require(wheel_width > 0 && wheel_offset > 0, "wheel_width and wheel_offset must be > 0 m");
  require(body.wheels.wheelbase > 0 && body.wheels.track > 0, "wheelbase and track must be > 0 m");
  require(body.chassis_length > 0 && body.chassis_width > 0 && body.clearance >= 0,
          "the chassis box must have a positive size and clearance >= 0");
  require(body.samples_along >= 2 && body.samples_across >= 2 && body.rim_samples >= 2,
          "samples_along, samples_across and rim_samples must be >= 2");
}

KinematicHusky::KinematicHusky(Grid heights, double origin_x, double origin_y, double resolution,
                               KinematicHuskyParams params)
    : heights_(std::move(heights)), params_(params) {
  if (heights_.rows() < 2 || heights_.cols() < 2) {
    throw std::invalid_argument("KinematicHusky: the height grid must be at least 2 x 2");
  }
  if (!heights_.allFinite()) throw std::invalid_argument("KinematicHusky: heights must be finite");
  if (!(resolution > 0) || !std::isfinite(resolution)) {
    throw std::invalid_argument("KinematicHusky: resolution must be > 0 m");
  }
  params_.validate();
  // Sample (iy, ix) is cell (row iy, column ix), centred on it.
  mapping_.origin = {origin_x, origin_y};
  mapping_.row_step = {0.0, resolution};
  mapping_.col_step = {resolution, 0.0};
}

std::optional<Stance> KinematicHusky::stanceAt(double x, double y, double yaw) const {
  return restOnGround(heights_, mapping_, {x, y, yaw}, params_.body);
}

const KinematicHuskyState& KinematicHusky::reset(double x, double y, double yaw) {
  const auto s = stanceAt(x, y, yaw);
  if (!s) {
    throw std::invalid_argument("KinematicHusky::reset: (" + std::to_string(x) + ", " +
                                std::to_string(y) + ") m puts a wheel off the grid");
  }
  state_ = KinematicHuskyState{};
  state_.x = x;
  state_.y = y;
  state_.yaw = std::remainder(yaw, 2 * M_PI);
  settle(*s);
  return state_;
}

void KinematicHusky::setDiscs(std::vector<Disc> discs) {
  for (const Disc& d : discs) {
    if (!(d.radius > 0) || !std::isfinite(d.x) || !std::isfinite(d.y)) {
      throw std::invalid_argument(
          "KinematicHusky::setDiscs: a disc needs a finite centre and "
          "radius > 0 m");
    }
  }
  discs_ = std::move(discs);
  state_.touched = touching();
}

const KinematicHuskyState& KinematicHusky::step(double v, double omega) {
  if (!std::isfinite(v) || !std::isfinite(omega)) {
    throw std::invalid_argument("KinematicHusky::step: the command must be finite");
  }
  v = std::clamp(v, -params_.max_v, params_.max_v);
  omega = std::clamp(omega, -params_.max_omega, params_.max_omega);
  const double dt = params_.control_dt / params_.substeps;
  state_.v = v;
  state_.omega = omega;
  for (int i = 0; i < params_.substeps; ++i) {
    // Along the ground at v: the heading's horizontal share is cos(pitch). The midpoint heading
    // makes a constant command an arc.
    const double yaw = state_.yaw + 0.5 * omega * dt;
    const double ds = v * dt * std::cos(state_.pitch);
    const double excess = std::abs(std::tan(state_.roll)) - params_.lateral_friction;
    // Left side up (roll > 0): downhill is to the right.
    const double slide =
        excess > 0 ? -std::copysign(params_.slip_gain * excess * dt, state_.roll) : 0.0;
    const double x = state_.x + ds * std::cos(yaw) - slide * std::sin(yaw);
    const double y = state_.y + ds * std::sin(yaw) + slide * std::cos(yaw);
    const double new_yaw = std::remainder(state_.yaw + omega * dt, 2 * M_PI);
    const auto s = stanceAt(x, y, new_yaw);
    if (!s) {  // the edge of the grid: stand where it still stood
      state_.v = state_.omega = 0;
      break;
    }
    state_.x = x;
    state_.y = y;
    state_.yaw = new_yaw;
    settle(*s);
  }
  state_.t += params_.control_dt;
  state_.touched = touching();
  return state_;
}

void KinematicHusky::settle(const Stance& s) {
  state_.z = s.z;
  state_.roll = s.tilt.roll;
  state_.pitch = s.tilt.pitch;
  state_.up_z = std::cos(s.tilt.roll) * std::cos(s.tilt.pitch);
  state_.protrusion = s.protrusion_samples > 0 ? s.protrusion : 0.0;
  state_.chassis_contact = s.protrusion_samples > 0 && s.protrusion > params_.body.clearance;
}

std::vector<int> KinematicHusky::touching() const {
  // The body seen from above: the chassis box, and the box around the four wheels.
  const double box_x = params_.body.chassis_length / 2, box_y = params_.body.chassis_width / 2;
  const double wheels_x = params_.body.wheels.wheelbase / 2 + params_.body.wheel_radius;
  const double wheels_y = params_.wheel_offset + params_.wheel_width / 2;
  const double c = std::cos(state_.yaw), s = std::sin(state_.yaw);
  std::vector<int> out;
  for (std::size_t i = 0; i < discs_.size(); ++i) {
    const double dx = discs_[i].x - state_.x, dy = discs_[i].y - state_.y;
    const Eigen::Vector2d p(c * dx + s * dy, -s * dx + c * dy);  // in the robot frame
    const double gap =
        std::min(distanceToBox(p, box_x, box_y), distanceToBox(p, wheels_x, wheels_y));
    if (gap < discs_[i].radius) out.push_back(static_cast<int>(i));
  }
  return out;
}

TerrainSampler::TerrainSampler(Heights heights, double origin_x, double origin_y, double resolution)
    : heights_(std::move(heights)),
      origin_x_(origin_x),
      origin_y_(origin_y),
      resolution_(resolution),
      inverse_resolution_(1.0 / resolution) {
  if (heights_.rows() < 2 || heights_.cols() < 2) {
    throw std::invalid_argument("TerrainSampler: the height grid must be at least 2 x 2");
  }
  if (!heights_.allFinite()) throw std::invalid_argument("TerrainSampler: heights must be finite");
  if (!(resolution > 0) || !std::isfinite(resolution)) {
    throw std::invalid_argument("TerrainSampler: resolution must be > 0 m");
  }
}

double TerrainSampler::heightAt(double x, double y) const {
  const double u = (x - origin_x_) * inverse_resolution_, w = (y - origin_y_) * inverse_resolution_;
  if (!(u >= 0 && u <= heights_.cols() - 1 && w >= 0 && w <= heights_.rows() - 1)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return bilinear(heights_, u, w);
}

TerrainSampler::Elevation TerrainSampler::maxElevation(int n, double resolution, int k, double x,
                                                       double y, double yaw,
                                                       double reference_z) const {
  if (n < 1 || k < 1 || !(resolution > 0)) {
    throw std::invalid_argument(
        "TerrainSampler::maxElevation: n and k must be >= 1 and the "
        "resolution > 0 m");
  }
  const CellMapping m = CellMapping::headingAligned(n, resolution, x, y, yaw);
  // Sub-sample (i, j) of the fine (n k) x (n k) lattice lies in cell (i / k, j / k), at
  // first + i row + j col [m]: sub-cell centres (a + 0.5) / k - 0.5 of a step from the centre.
  const Eigen::Vector2d row = m.row_step / k, col = m.col_step / k;
  const Eigen::Vector2d first = m.origin + (0.5 / k - 0.5) * (m.row_step + m.col_step);
  Elevation out{Grid::Zero(n, n), MaskGrid::Constant(n, n, true)};
  // The lattice in the terrain's sample coordinates (u along x, w along y): affine in (i, j).
  const double u0 = (first.x() - origin_x_) * inverse_resolution_;
  const double w0 = (first.y() - origin_y_) * inverse_resolution_;
  const double ui = row.x() * inverse_resolution_, wi = row.y() * inverse_resolution_;
  const double uj = col.x() * inverse_resolution_, wj = col.y() * inverse_resolution_;
  const double u_max = heights_.cols() - 1, w_max = heights_.rows() - 1;
  const auto inside = [&](double i, double j) {
    const double u = u0 + i * ui + j * uj, w = w0 + i * wi + j * wj;
    return u >= 0 && u <= u_max && w >= 0 && w <= w_max;
  };
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      // The terrain is convex: a cell whose corner sub-samples lie on it lies on it whole.
      const int i0 = r * k, j0 = c * k, i1 = i0 + k - 1, j1 = j0 + k - 1;
      if (!(inside(i0, j0) && inside(i0, j1) && inside(i1, j0) && inside(i1, j1))) {
        out.observed(r, c) = false;
        continue;
      }
      double highest = -std::numeric_limits<double>::infinity();
      for (int i = i0; i <= i1; ++i) {
        double u = u0 + i * ui + j0 * uj, w = w0 + i * wi + j0 * wj;
        for (int j = j0; j <= j1; ++j, u += uj, w += wj) {
          highest = std::max(highest, bilinear(heights_, u, w));
        }
      }
      out.elevation(r, c) = static_cast<float>(highest - reference_z);
    }
  }
  return out;
}

}  // namespace terp_local_planner
