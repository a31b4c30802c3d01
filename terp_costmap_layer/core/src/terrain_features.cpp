#include "terp_costmap_layer/terrain_features.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace terp_costmap_layer {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Lower envelope of the parabolas (x - q)^2 + f(q) over q (Felzenszwalb & Huttenlocher, 2012):
// for each x in [0, n), the q that minimises it. Entries with f(q) = inf take no part; if all
// are inf, `argmin` is filled with -1.
void lowerEnvelope(const std::vector<double>& f, std::vector<int>& argmin) {
  const int n = static_cast<int>(f.size());
  std::vector<int> v(n);
  std::vector<double> z(n + 1);
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == kInf) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInf;
      z[1] = kInf;
      continue;
    }
    const auto intersection = [&f, q](int p) {
      return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p));
    };
    double s = intersection(v[k]);
    while (s <= z[k]) {  // terminates at k == 0 since z[0] = -inf and s is finite
      --k;
      s = intersection(v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  argmin.assign(n, -1);
  if (k < 0) return;
  int j = 0;
  for (int x = 0; x < n; ++x) {
    while (z[j + 1] < x) ++j;
    argmin[x] = v[j];
  }
}

}  // namespace

void nearestNeighbourFill(Grid& values, const MaskGrid& observed) {
  if (values.rows() != observed.rows() || values.cols() != observed.cols()) {
    throw std::invalid_argument("nearestNeighbourFill: values and observed mask differ in shape");
  }
  const int rows = static_cast<int>(values.rows());
  const int cols = static_cast<int>(values.cols());
  if (rows == 0 || cols == 0 || !observed.any()) return;

  // Pass 1, per column: the nearest observed row (ties to the smaller row).
  Eigen::MatrixXi nearest_row(rows, cols);
  for (int c = 0; c < cols; ++c) {
    int above = -1;
    for (int r = 0; r < rows; ++r) {
      if (observed(r, c)) above = r;
      nearest_row(r, c) = above;
    }
    int below = -1;
    for (int r = rows - 1; r >= 0; --r) {
      if (observed(r, c)) below = r;
      const int a = nearest_row(r, c);
      if (below >= 0 && (a < 0 || below - r < r - a)) nearest_row(r, c) = below;
    }
  }

  // Pass 2, per row: squared distance = (column offset)^2 + (row offset within that column)^2.
  const Grid source = values;
  std::vector<double> f(cols);
  std::vector<int> best_col;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int nr = nearest_row(r, c);
      f[c] = nr < 0 ? kInf : double(nr - r) * (nr - r);
    }
    lowerEnvelope(f, best_col);
    for (int c = 0; c < cols; ++c) {
      if (observed(r, c)) continue;
      const int bc = best_col[c];
      values(r, c) = source(nearest_row(r, bc), bc);
    }
  }
}

Grid normalizedElevation(const Grid& elevation, double ground_clearance) {
  if (elevation.size() == 0) return elevation;
  const float span = elevation.maxCoeff() - elevation.minCoeff();
  const float c = static_cast<float>(ground_clearance);
  const float offset = 0.1f * span;
  return elevation.unaryExpr([c, offset](float e) { return e - c > 0.f ? e - c + offset : e - c; });
}

Grid elevationGradient(const Grid& elevation, double resolution) {
  const Eigen::Index rows = elevation.rows();
  const Eigen::Index cols = elevation.cols();
  Grid out(rows, cols);
  if (rows < 2 || cols < 2) {
    throw std::invalid_argument("elevationGradient: the grid needs at least 2 x 2 cells");
  }
  const auto derivative = [](float before, float after, double span) {
    return static_cast<float>((after - before) / span);
  };
  const double h = resolution;
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (Eigen::Index c = 0; c < cols; ++c) {
      const float dr = r == 0 ? derivative(elevation(0, c), elevation(1, c), h)
                       : r == rows - 1
                           ? derivative(elevation(r - 1, c), elevation(r, c), h)
                           : derivative(elevation(r - 1, c), elevation(r + 1, c), 2 * h);
      const float dc = c == 0 ? derivative(elevation(r, 0), elevation(r, 1), h)
                       : c == cols - 1
                           ? derivative(elevation(r, c - 1), elevation(r, c), h)
                           : derivative(elevation(r, c - 1), elevation(r, c + 1), 2 * h);
      out(r, c) = std::sqrt(dr * dr + dc * dc);
    }
  }
  return out;
}

MaskGrid stepCells(const Grid& elevation, const MaskGrid& observed, double max_step,
                   double slope_reach, double resolution) {
  if (elevation.rows() != observed.rows() || elevation.cols() != observed.cols()) {
    throw std::invalid_argument("stepCells: elevation and observed mask differ in shape");
  }
  if (!std::isfinite(slope_reach) || slope_reach < 0.0 ||
      (slope_reach > 0.0 && !(std::isfinite(resolution) && resolution > 0.0))) {
    throw std::invalid_argument("stepCells: slope_reach must be >= 0, and with it resolution > 0");
  }
  const int rows = static_cast<int>(elevation.rows()), cols = static_cast<int>(elevation.cols());
  MaskGrid out = MaskGrid::Zero(rows, cols);
  if (!(max_step > 0)) return out;
  // One line of cells at a time (a row or a column), read through its i-th cell's height and
  // observed flag, marking through `mark(i)`; `across(i)` is the cell's height change per cell
  // across the line (0 where slope_reach is 0).
  const auto line = [&](int length, auto&& height, auto&& seen, auto&& across, auto&& mark) {
    const auto difference = [&](int i, double& d) {  // edge (i, i + 1), if both cells are seen
      if (i < 0 || i + 1 >= length || !seen(i) || !seen(i + 1)) return false;
      d = double(height(i + 1)) - height(i);
      return true;
    };
    for (int i = 0; i + 1 < length; ++i) {
      double d = 0, before = 0, after = 0;
      if (!difference(i, d)) continue;
      const bool has_before = difference(i - 1, before), has_after = difference(i + 1, after);
      const int count = int(has_before) + int(has_after);
      const double expected =
          count ? ((has_before ? before : 0.0) + (has_after ? after : 0.0)) / count : 0.0;
      double allowance = 0.0;
      if (slope_reach > 0.0) {
        const double per_cell = std::hypot(expected, 0.5 * (across(i) + across(i + 1)));
        allowance = slope_reach * per_cell / resolution;
      }
      if (std::abs(d - expected) > max_step + allowance) {
        mark(i);
        mark(i + 1);
      }
    }
  };
  // The height change per cell at (r, c) along the other axis, between observed neighbours:
  // a central difference, one-sided beside an unobserved cell, 0 with neither.
  const auto slopeAt = [&](int r, int c, int dr, int dc) -> double {
    if (!(slope_reach > 0.0)) return 0.0;
    const auto seenAt = [&](int rr, int cc) {
      return rr >= 0 && rr < rows && cc >= 0 && cc < cols && observed(rr, cc);
    };
    const bool lo = seenAt(r - dr, c - dc), hi = seenAt(r + dr, c + dc);
    if (lo && hi) return 0.5 * (double(elevation(r + dr, c + dc)) - elevation(r - dr, c - dc));
    if (hi) return double(elevation(r + dr, c + dc)) - elevation(r, c);
    if (lo) return double(elevation(r, c)) - elevation(r - dr, c - dc);
    return 0.0;
  };
  for (int r = 0; r < rows; ++r) {
    line(
        cols, [&](int i) { return elevation(r, i); }, [&](int i) { return observed(r, i); },
        [&](int i) { return slopeAt(r, i, 1, 0); }, [&](int i) { out(r, i) = true; });
  }
  for (int c = 0; c < cols; ++c) {
    line(
        rows, [&](int i) { return elevation(i, c); }, [&](int i) { return observed(i, c); },
        [&](int i) { return slopeAt(i, c, 0, 1); }, [&](int i) { out(i, c) = true; });
  }
  return out;
}

MaskGrid faceCells(const Grid& column_span, const Grid& gradient, double column_size,
                   double max_face) {
  MaskGrid out = MaskGrid::Zero(gradient.rows(), gradient.cols());
  if (!(max_face > 0) || column_span.size() == 0) return out;
  if (column_span.rows() != gradient.rows() || column_span.cols() != gradient.cols()) {
    throw std::invalid_argument("faceCells: column spans and gradient differ in shape");
  }
  const float slope_reach = static_cast<float>(std::sqrt(2.0) * column_size);
  out = column_span.array() > static_cast<float>(max_face) + slope_reach * gradient.array();
  return out;
}

Eigen::VectorXf headingGradientVector(const Grid& gradient) {
  const int n = static_cast<int>(gradient.rows());
  const int centre = n / 2;
  Eigen::VectorXf h(centre);
  for (int k = 1; k <= centre; ++k) h(k - 1) = gradient(centre - k, centre);
  return h;
}

}  // namespace terp_costmap_layer
