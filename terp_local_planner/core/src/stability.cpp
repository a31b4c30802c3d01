#include "terp_local_planner/stability.h"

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
  // Four points at (+-L/2, +-W/2): the least-squares slopes are the mean differences.
  const double a = ((z[0][0] + z[0][1]) - (z[1][0] + z[1][1])) / (2 * wheels.wheelbase);
  const double b = ((z[0][0] + z[1][0]) - (z[0][1] + z[1][1])) / (2 * wheels.track);
  Tilt t;
  t.pitch = -std::atan(a);
  t.roll = std::atan(b / std::sqrt(1 + a * a));
  return t;
}

}  // namespace terp_local_planner
