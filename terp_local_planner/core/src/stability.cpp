#include "terp_local_planner/stability.h"

namespace terp_local_planner {

std::optional<double> groundHeight(const Grid& elevation, const CellMapping& mapping,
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
  const int r0 = std::min(static_cast<int>(r), rows - 1),
            c0 = std::min(static_cast<int>(c), cols - 1);
  const int r1 = std::min(r0 + 1, rows - 1), c1 = std::min(c0 + 1, cols - 1);
  const double fr = r - r0, fc = c - c0;
  const double h = (1 - fr) * ((1 - fc) * elevation(r0, c0) + fc * elevation(r0, c1)) +
                   fr * ((1 - fc) * elevation(r1, c0) + fc * elevation(r1, c1));
  if (!std::isfinite(h)) return std::nullopt;
  return h;
}

std::optional<Tilt> predictTilt(const Grid& elevation, const CellMapping& mapping,
                                const Eigen::Vector3d& pose, const WheelContacts& wheels) {
  const Eigen::Vector2d ahead(std::cos(pose.z()), std::sin(pose.z()));
  const Eigen::Vector2d left(-ahead.y(), ahead.x());
  const Eigen::Vector2d centre = pose.head<2>();
  double z[2][2];  // [front, rear][left, right]
  for (int f = 0; f < 2; ++f) {
    for (int l = 0; l < 2; ++l) {
      const double x = (f == 0 ? 0.5 : -0.5) * wheels.wheelbase;
      const double y = (l == 0 ? 0.5 : -0.5) * wheels.track;
      const auto h = groundHeight(elevation, mapping, centre + x * ahead + y * left);
      if (!h) return std::nullopt;
      z[f][l] = *h;
    }
  }
  // Four points at (+-L/2, +-W/2): the least-squares slopes are the mean differences.
  const double a = ((z[0][0] + z[0][1]) - (z[1][0] + z[1][1])) / (2 * wheels.wheelbase);
  const double b = ((z[0][0] + z[1][0]) - (z[0][1] + z[1][1])) / (2 * wheels.track);
  Tilt t;
  t.pitch = -std::atan(a);
  t.roll = std::atan(b / std::sqrt(1 + a * a));
  return t;
}

}  // namespace terp_local_planner
