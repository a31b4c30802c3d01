#include "terp_local_planner/stability.h"

#include <array>
#include <limits>
#include <stdexcept>
#include <utility>

namespace terp_local_planner {

namespace {

/// The four cell centres around a point and its fractional position between them.
struct Bilinear {
  int r0, c0, r1, c1;
  double fr, fc;  ///< in [0, 1]: towards r1, c1
};

/// nullopt outside the grid (beyond half a cell past the outer centres) or for a non-finite p.
std::optional<Bilinear> bilinearAt(const Grid& elevation, const CellMapping& mapping,
                                   const Eigen::Vector2d& p) {
  const int rows = static_cast<int>(elevation.rows()), cols = static_cast<int>(elevation.cols());
  if (rows == 0 || cols == 0) return std::nullopt;
  const Eigen::Vector2d rc = mapping.cellCoordinates(p);
  if (!rc.allFinite() || rc.x() < -0.5 || rc.x() >= rows - 0.5 || rc.y() < -0.5 ||
      rc.y() >= cols - 0.5) {
    return std::nullopt;
  }
  // The four centres around p, clamped to the grid (the border's half cell reads the border).
  const double r = std::clamp(rc.x(), 0.0, rows - 1.0), c = std::clamp(rc.y(), 0.0, cols - 1.0);
  Bilinear b;
  b.r0 = std::min(static_cast<int>(r), rows - 1);
  b.c0 = std::min(static_cast<int>(c), cols - 1);
  b.r1 = std::min(b.r0 + 1, rows - 1);
  b.c1 = std::min(b.c0 + 1, cols - 1);
  b.fr = r - b.r0;
  b.fc = c - b.c0;
  return b;
}

/// Where a wheel touches the ground: off the grid (or not finite), on unmeasured ground, or at a
/// known height.
struct Contact {
  enum Kind { kOff, kUnknown, kKnown } kind = kOff;
  double height = 0;  ///< [m] when kKnown
};

Contact contactAt(const Grid& elevation, const CellMapping& mapping, const Eigen::Vector2d& p,
                  const MaskGrid* observed) {
  const auto b = bilinearAt(elevation, mapping, p);
  if (!b) return {};
  double h;
  if (observed == nullptr) {
    h = (1 - b->fr) * ((1 - b->fc) * elevation(b->r0, b->c0) + b->fc * elevation(b->r0, b->c1)) +
        b->fr * ((1 - b->fc) * elevation(b->r1, b->c0) + b->fc * elevation(b->r1, b->c1));
  } else {
    const int cells[4][2] = {{b->r0, b->c0}, {b->r0, b->c1}, {b->r1, b->c0}, {b->r1, b->c1}};
    const double weights[4] = {(1 - b->fr) * (1 - b->fc), (1 - b->fr) * b->fc, b->fr * (1 - b->fc),
                               b->fr * b->fc};
    double sum = 0, weight = 0;
    for (int i = 0; i < 4; ++i) {
      const int r = cells[i][0], c = cells[i][1];
      if (weights[i] == 0 || !(*observed)(r, c)) continue;
      sum += weights[i] * elevation(r, c);
      weight += weights[i];
    }
    if (weight < 0.5) return {Contact::kUnknown, 0};
    h = sum / weight;
  }
  if (!std::isfinite(h)) return {};
  return {Contact::kKnown, h};
}

/// The least-squares plane through contact heights z[front, rear][left, right] at (+-L/2, +-W/2)
/// (for four points on a rectangle, the mean differences), its height at the centre and its tilt.
Stance planeThrough(const double z[2][2], const WheelContacts& w) {
  Stance s;
  s.slope_ahead = ((z[0][0] + z[0][1]) - (z[1][0] + z[1][1])) / (2 * w.wheelbase);
  s.slope_left = ((z[0][0] + z[1][0]) - (z[0][1] + z[1][1])) / (2 * w.track);
  s.z = (z[0][0] + z[0][1] + z[1][0] + z[1][1]) / 4;
  s.tilt.pitch = -std::atan(s.slope_ahead);
  s.tilt.roll = std::atan(s.slope_left / std::sqrt(1 + s.slope_ahead * s.slope_ahead));
  return s;
}

}  // namespace

std::optional<double> groundHeight(const Grid& elevation, const CellMapping& mapping,
                                   const Eigen::Vector2d& p, const MaskGrid* observed) {
  const Contact c = contactAt(elevation, mapping, p, observed);
  if (c.kind != Contact::kKnown) return std::nullopt;
  return c.height;
}

std::optional<Tilt> predictTilt(const Grid& elevation, const CellMapping& mapping,
                                const Eigen::Vector3d& pose, const WheelContacts& wheels,
                                const MaskGrid* observed) {
  const Eigen::Vector2d ahead(std::cos(pose.z()), std::sin(pose.z()));
  const Eigen::Vector2d left(-ahead.y(), ahead.x());
  const Eigen::Vector2d centre = pose.head<2>();
  double z[2][2];  // [front, rear][left, right]
  int unknown = 0, uf = 0, ul = 0;
  for (int f = 0; f < 2; ++f) {
    for (int l = 0; l < 2; ++l) {
      const double x = (f == 0 ? 0.5 : -0.5) * wheels.wheelbase;
      const double y = (l == 0 ? 0.5 : -0.5) * wheels.track;
      const Contact c = contactAt(elevation, mapping, centre + x * ahead + y * left, observed);
      if (c.kind == Contact::kOff) return std::nullopt;
      if (c.kind == Contact::kUnknown) {
        if (++unknown > 1) return std::nullopt;
        uf = f;
        ul = l;
        continue;
      }
      z[f][l] = c.height;
    }
  }
  // One contact unknown: the plane through the other three (its neighbours along the two sides
  // of the rectangle, less the opposite corner).
  if (unknown == 1) z[uf][ul] = z[1 - uf][ul] + z[uf][1 - ul] - z[1 - uf][1 - ul];
  return planeThrough(z, wheels).tilt;
}

std::optional<Stance> restOnGround(const Grid& elevation, const CellMapping& mapping,
                                   const Eigen::Vector3d& pose, const BodyGeometry& body) {
  if (body.samples_along < 2 || body.samples_across < 2 || body.rim_samples < 2) {
    throw std::invalid_argument(
        "BodyGeometry: samples_along, samples_across and rim_samples must be >= 2");
  }
  if (!(body.wheel_radius >= 0)) throw std::invalid_argument("BodyGeometry: wheel_radius < 0");
  const Eigen::Vector2d ahead(std::cos(pose.z()), std::sin(pose.z()));
  const Eigen::Vector2d left(-ahead.y(), ahead.x());
  const Eigen::Vector2d centre = pose.head<2>();
  const auto& w = body.wheels;
  double z[2][2];  // [front, rear][left, right]
  for (int f = 0; f < 2; ++f) {
    for (int l = 0; l < 2; ++l) {
      const double x = (f == 0 ? 0.5 : -0.5) * w.wheelbase;
      const double y = (l == 0 ? 0.5 : -0.5) * w.track;
      const Eigen::Vector2d axle = centre + x * ahead + y * left;
      const auto h = groundHeight(elevation, mapping, axle);
      if (!h) return std::nullopt;
      z[f][l] = *h;
      // The rim at s ahead of the axle lies r - sqrt(r^2 - s^2) above the wheel's lowest point:
      // the wheel rests where that clearance is used up first.
      const double r = body.wheel_radius;
      for (int i = 0; r > 0 && i < body.rim_samples; ++i) {
        const double s = r * (2.0 * i / (body.rim_samples - 1) - 1.0);
        const auto g = groundHeight(elevation, mapping, axle + s * ahead);
        if (g) z[f][l] = std::max(z[f][l], *g - (r - std::sqrt(r * r - s * s)));
      }
    }
  }
  Stance s = planeThrough(z, w);
  if (body.rigid) {
    // The contacts' twist: how far the diagonal pairs' mean heights differ. The body rests on
    // the higher pair and on one of the other two wheels (the plane through any three corners of
    // a rectangle puts the fourth at the sum of its neighbours less the opposite corner); the
    // last wheel hangs. Of the two, the one that tilts it less.
    const bool main_higher = z[0][0] + z[1][1] >= z[0][1] + z[1][0];
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [f, l] : main_higher ? std::array<std::pair<int, int>, 2>{{{0, 1}, {1, 0}}}
                                          : std::array<std::pair<int, int>, 2>{{{0, 0}, {1, 1}}}) {
      double hung[2][2] = {{z[0][0], z[0][1]}, {z[1][0], z[1][1]}};
      hung[f][l] = z[1 - f][l] + z[f][1 - l] - z[1 - f][1 - l];
      const Stance tripod = planeThrough(hung, w);
      const double tilt = std::max(std::abs(tripod.tilt.roll), std::abs(tripod.tilt.pitch));
      if (tilt < best) best = tilt, s = tripod;
    }
  }
  s.protrusion = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < body.samples_along; ++i) {
    const double x =
        body.chassis_length * (static_cast<double>(i) / (body.samples_along - 1) - 0.5);
    for (int j = 0; j < body.samples_across; ++j) {
      const double y =
          body.chassis_width * (static_cast<double>(j) / (body.samples_across - 1) - 0.5);
      const auto h = groundHeight(elevation, mapping, centre + x * ahead + y * left);
      if (!h) continue;
      s.protrusion = std::max(s.protrusion, *h - (s.z + s.slope_ahead * x + s.slope_left * y));
      ++s.protrusion_samples;
    }
  }
  return s;
}

}  // namespace terp_local_planner
