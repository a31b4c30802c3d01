#include "terp_costmap_layer/scan_simulator.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

namespace terp_costmap_layer {

PointMatrix simulateScan(const HeightField& terrain, const RobotPose& sensor,
                         const ScanPattern& pattern) {
  if (pattern.rings < 1 || pattern.azimuth_samples < 1 || !(pattern.march_step > 0) ||
      !(pattern.max_range > pattern.min_range) || std::isnan(pattern.ceiling) ||
      !sensor.isFinite()) {
    throw std::invalid_argument("simulateScan: invalid scan pattern or sensor pose");
  }
  constexpr double kDeg = M_PI / 180.0;
  std::mt19937 rng(pattern.seed);
  std::normal_distribution<double> noise(0.0, pattern.range_noise);
  std::vector<Eigen::Vector3f> hits;
  hits.reserve(static_cast<std::size_t>(pattern.rings) * pattern.azimuth_samples);
  for (int ring = 0; ring < pattern.rings; ++ring) {
    const double elevation =
        pattern.rings == 1
            ? pattern.min_elevation
            : pattern.min_elevation +
                  (pattern.max_elevation - pattern.min_elevation) * ring / (pattern.rings - 1);
    const double ce = std::cos(elevation * kDeg), se = std::sin(elevation * kDeg);
    for (int k = 0; k < pattern.azimuth_samples; ++k) {
      const double azimuth = sensor.yaw + 2.0 * M_PI * k / pattern.azimuth_samples;
      const double dx = ce * std::cos(azimuth), dy = ce * std::sin(azimuth), dz = se;
      const auto above = [&](double t) {
        return sensor.z + t * dz - terrain(sensor.x + t * dx, sensor.y + t * dy);
      };
      double prev = pattern.min_range;
      if (above(prev) <= 0) continue;  // starts inside the terrain
      double hit = -1;
      // A rising ray that is above the ceiling stays above the terrain.
      const double t_max =
          dz > 0 ? std::min(pattern.max_range, std::max(0.0, (pattern.ceiling - sensor.z) / dz))
                 : pattern.max_range;
      for (double t = prev + pattern.march_step; t <= t_max + pattern.march_step + 1e-9;
           prev = t, t += pattern.march_step) {
        if (t > pattern.max_range + 1e-9) break;
        if (above(t) > 0) continue;
        double lo = prev, hi = t;  // above(lo) > 0 >= above(hi)
        for (int i = 0; i < 20; ++i) {
          const double mid = 0.5 * (lo + hi);
          (above(mid) > 0 ? lo : hi) = mid;
        }
        hit = hi;
        break;
      }
      if (hit < 0) continue;
      if (pattern.range_noise > 0) hit = std::max(0.0, hit + noise(rng));
      hits.emplace_back(sensor.x + hit * dx, sensor.y + hit * dy, sensor.z + hit * dz);
    }
  }
  PointMatrix out(static_cast<Eigen::Index>(hits.size()), 3);
  for (std::size_t i = 0; i < hits.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = hits[i];
  return out;
}

HeightField gridHeightField(Grid heights, double origin_x, double origin_y, double resolution) {
  if (heights.rows() < 2 || heights.cols() < 2 || !(resolution > 0) || !heights.allFinite()) {
    throw std::invalid_argument(
        "gridHeightField: needs a finite grid of at least 2 x 2 and a positive resolution");
  }
  return [h = std::move(heights), origin_x, origin_y, resolution](double x, double y) {
    const double fx = std::clamp((x - origin_x) / resolution, 0.0, double(h.cols() - 1));
    const double fy = std::clamp((y - origin_y) / resolution, 0.0, double(h.rows() - 1));
    const auto ix = std::min<Eigen::Index>(static_cast<Eigen::Index>(fx), h.cols() - 2);
    const auto iy = std::min<Eigen::Index>(static_cast<Eigen::Index>(fy), h.rows() - 2);
    const double ax = fx - ix, ay = fy - iy;
    return (1 - ay) * ((1 - ax) * h(iy, ix) + ax * h(iy, ix + 1)) +
           ay * ((1 - ax) * h(iy + 1, ix) + ax * h(iy + 1, ix + 1));
  };
}

HeightfieldScene::HeightfieldScene(Grid heights, double origin_x, double origin_y,
                                   double resolution)
    : heights_(std::move(heights)),
      origin_x_(origin_x),
      origin_y_(origin_y),
      resolution_(resolution) {
  if (heights_.rows() < 2 || heights_.cols() < 2 || !heights_.allFinite() || !(resolution > 0) ||
      !std::isfinite(resolution) || !std::isfinite(origin_x) || !std::isfinite(origin_y)) {
    throw std::invalid_argument(
        "HeightfieldScene: needs a finite grid of at least 2 x 2, a finite origin and a positive "
        "resolution");
  }
  const Eigen::Index rows = heights_.rows() - 1, cols = heights_.cols() - 1;
  cell_max_.resize(rows, cols);
  for (Eigen::Index iy = 0; iy < rows; ++iy) {
    for (Eigen::Index ix = 0; ix < cols; ++ix) {
      cell_max_(iy, ix) = heights_.block(iy, ix, 2, 2).maxCoeff();
    }
  }
  block_max_.resize((rows + kBlock - 1) / kBlock, (cols + kBlock - 1) / kBlock);
  for (Eigen::Index by = 0; by < block_max_.rows(); ++by) {
    for (Eigen::Index bx = 0; bx < block_max_.cols(); ++bx) {
      block_max_(by, bx) =
          cell_max_
              .block(by * kBlock, bx * kBlock, std::min<Eigen::Index>(kBlock, rows - by * kBlock),
                     std::min<Eigen::Index>(kBlock, cols - bx * kBlock))
              .maxCoeff();
    }
  }
}

void HeightfieldScene::setCylinders(std::vector<SceneCylinder> cylinders) {
  for (const SceneCylinder& c : cylinders) {
    if (!(c.radius > 0) || !(c.z_top > c.z_bottom) || !std::isfinite(c.x) || !std::isfinite(c.y) ||
        !std::isfinite(c.z_top) || !std::isfinite(c.z_bottom) || !std::isfinite(c.radius)) {
      throw std::invalid_argument(
          "HeightfieldScene: a cylinder needs a finite axis, radius > 0 and z_top > z_bottom");
    }
  }
  cylinders_ = std::move(cylinders);
}

namespace {

// Visits the cells of size `size` (index units) that the segment P(t) = p + t q, t in
// [t_begin, t_end], crosses, in order, as visit(ix, iy, t0, t1) -> true to stop; cells are
// clamped to [0, nx) x [0, ny) (the segment lies inside up to rounding).
template <class Visit>
void walkCells(double px, double py, double qx, double qy, double t_begin, double t_end,
               double size, int nx, int ny, const Visit& visit) {
  const double inf = std::numeric_limits<double>::infinity();
  const double tm = t_begin + 1e-9 * (t_end - t_begin);  // inside the first cell
  int ix = std::clamp(static_cast<int>(std::floor((px + tm * qx) / size)), 0, nx - 1);
  int iy = std::clamp(static_cast<int>(std::floor((py + tm * qy) / size)), 0, ny - 1);
  const int sx = qx > 0 ? 1 : -1, sy = qy > 0 ? 1 : -1;
  // t at which the segment leaves the current cell across x and across y.
  double tx = qx != 0 ? ((ix + (sx > 0 ? 1 : 0)) * size - px) / qx : inf;
  double ty = qy != 0 ? ((iy + (sy > 0 ? 1 : 0)) * size - py) / qy : inf;
  const double dtx = qx != 0 ? size / std::abs(qx) : inf, dty = qy != 0 ? size / std::abs(qy) : inf;
  double t0 = t_begin;
  while (t0 < t_end) {
    const double t1 = std::min({tx, ty, t_end});
    if (visit(ix, iy, t0, t1)) return;
    t0 = t1;
    if (tx < ty) {
      ix += sx;
      tx += dtx;
    } else {
      iy += sy;
      ty += dty;
    }
    if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) return;
  }
}

}  // namespace

double HeightfieldScene::cellHit(int ix, int iy, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                 double t0, double t1) const {
  const double h00 = heights_(iy, ix), h10 = heights_(iy, ix + 1);
  const double h01 = heights_(iy + 1, ix), h11 = heights_(iy + 1, ix + 1);
  // Fractional position in the cell along the ray: fu = a_u + t b_u, fw = a_w + t b_w.
  const double au = (o.x() - origin_x_) / resolution_ - ix, bu = d.x() / resolution_;
  const double aw = (o.y() - origin_y_) / resolution_ - iy, bw = d.y() / resolution_;
  const auto above = [&](double t, bool upper) {  // ray height minus the triangle's
    const double fu = au + t * bu, fw = aw + t * bw;
    const double ground = upper ? h11 + (1 - fu) * (h01 - h11) + (1 - fw) * (h10 - h11)
                                : h00 + fu * (h10 - h00) + fw * (h01 - h00);
    return o.z() + t * d.z() - ground;
  };
  // The diagonal fu + fw = 1 splits [t0, t1] into at most two pieces, each on one triangle.
  double pieces[3] = {t0, t1, t1};
  int count = 1;
  const double ds = bu + bw;
  if (ds != 0) {
    const double t_diag = (1 - au - aw) / ds;
    if (t_diag > t0 && t_diag < t1) {
      pieces[1] = t_diag;
      count = 2;
    }
  }
  for (int k = 0; k < count; ++k) {
    const double a = pieces[k], b = pieces[k + 1];
    const double mid = 0.5 * (a + b);
    const bool upper = au + mid * bu + aw + mid * bw > 1;
    const double fa = above(a, upper), fb = above(b, upper);
    if (fa == 0) return a;
    if ((fa > 0) != (fb > 0)) return a + (b - a) * fa / (fa - fb);
  }
  return -1;
}

double HeightfieldScene::terrainHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                    double t_end) const {
  // In index units: P(t) = p + t q; the terrain covers [0, cols - 1] x [0, rows - 1].
  const double px = (o.x() - origin_x_) / resolution_, py = (o.y() - origin_y_) / resolution_;
  const double qx = d.x() / resolution_, qy = d.y() / resolution_;
  const int cells_x = static_cast<int>(cell_max_.cols()),
            cells_y = static_cast<int>(cell_max_.rows());
  double ta = 0, tb = t_end;
  for (const auto& [p, q, extent] :
       {std::tuple{px, qx, double(cells_x)}, std::tuple{py, qy, double(cells_y)}}) {
    if (q == 0) {
      if (p < 0 || p > extent) return -1;
      continue;
    }
    const double u = (0 - p) / q, v = (extent - p) / q;
    ta = std::max(ta, std::min(u, v));
    tb = std::min(tb, std::max(u, v));
  }
  if (!(ta < tb)) return -1;
  // The ray's lowest height over [t0, t1] (it is straight).
  const auto lowest = [&](double t0, double t1) {
    return o.z() + std::min(t0 * d.z(), t1 * d.z());
  };
  double hit = -1;
  walkCells(px, py, qx, qy, ta, tb, kBlock, static_cast<int>(block_max_.cols()),
            static_cast<int>(block_max_.rows()), [&](int bx, int by, double b0, double b1) {
              if (lowest(b0, b1) > block_max_(by, bx)) return false;  // above the whole block
              walkCells(px, py, qx, qy, b0, b1, 1.0, cells_x, cells_y,
                        [&](int ix, int iy, double c0, double c1) {
                          if (lowest(c0, c1) > cell_max_(iy, ix)) return false;
                          hit = cellHit(ix, iy, o, d, c0, c1);
                          return hit >= 0;
                        });
              return hit >= 0;
            });
  return hit;
}

RayHits HeightfieldScene::cast(const Eigen::Vector3d& origin,
                               const Eigen::Ref<const Eigen::MatrixX3d>& directions,
                               double max_range) const {
  if (!origin.allFinite() || !(max_range > 0) || !std::isfinite(max_range) ||
      !directions.allFinite()) {
    throw std::invalid_argument(
        "HeightfieldScene::cast: needs a finite origin and directions and a positive range");
  }
  RayHits out;
  out.range = Eigen::VectorXd::Constant(directions.rows(), max_range);
  out.hit = Eigen::VectorXi::Constant(directions.rows(), -1);
  for (Eigen::Index r = 0; r < directions.rows(); ++r) {
    const Eigen::Vector3d d = directions.row(r).transpose();
    double best = max_range;
    int what = -1;
    const double t = terrainHit(origin, d, max_range);
    if (t >= 0 && t <= best) {
      best = t;
      what = 0;
    }
    for (std::size_t i = 0; i < cylinders_.size(); ++i) {
      const SceneCylinder& c = cylinders_[i];
      const double ox = origin.x() - c.x, oy = origin.y() - c.y;
      const double a = d.x() * d.x() + d.y() * d.y(), b = 2 * (ox * d.x() + oy * d.y());
      const double k = ox * ox + oy * oy - c.radius * c.radius;
      const bool over = k <= 0;  // the sensor is within the radius: only a cap can be hit
      if (over && origin.z() >= c.z_bottom && origin.z() <= c.z_top) continue;  // inside: past
      double t_c = -1;
      if (a > 0 && !over) {
        const double disc = b * b - 4 * a * k;
        if (disc >= 0) {
          const double t_side = (-b - std::sqrt(disc)) / (2 * a);
          const double z = origin.z() + t_side * d.z();
          if (t_side >= 0 && z >= c.z_bottom && z <= c.z_top) t_c = t_side;
        }
      }
      if (d.z() != 0) {
        for (const double z_cap : {c.z_top, c.z_bottom}) {
          const double t_cap = (z_cap - origin.z()) / d.z();
          const double x = ox + t_cap * d.x(), y = oy + t_cap * d.y();
          if (t_cap >= 0 && x * x + y * y <= c.radius * c.radius && (t_c < 0 || t_cap < t_c)) {
            t_c = t_cap;
          }
        }
      }
      if (t_c >= 0 && t_c < best) {
        best = t_c;
        what = 1 + static_cast<int>(i);
      }
    }
    out.range(r) = best;
    out.hit(r) = what;
  }
  return out;
}

}  // namespace terp_costmap_layer
