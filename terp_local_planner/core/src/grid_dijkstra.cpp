#include "terp_local_planner/grid_dijkstra.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>
#include <utility>

namespace terp_local_planner {

std::vector<Cell> DijkstraResult::pathTo(const Cell& target) const {
  std::vector<Cell> path;
  const int cols = static_cast<int>(cost.cols());
  if (target.row < 0 || target.row >= cost.rows() || target.col < 0 || target.col >= cols ||
      !std::isfinite(cost(target.row, target.col))) {
    return path;
  }
  for (int i = target.row * cols + target.col; i >= 0; i = previous[i]) {
    path.push_back({i / cols, i % cols});
  }
  std::reverse(path.begin(), path.end());
  return path;
}

Cell DijkstraResult::nearestReachable(const Eigen::Vector2d& target) const {
  Cell nearest{-1, -1};
  double best_distance = std::numeric_limits<double>::infinity(), best_cost = 0;
  for (int r = 0; r < cost.rows(); ++r) {
    for (int c = 0; c < cost.cols(); ++c) {
      if (!std::isfinite(cost(r, c))) continue;
      const double distance = std::hypot(target.x() - r, target.y() - c);
      if (distance < best_distance - 1e-9 ||
          (distance < best_distance + 1e-9 && cost(r, c) < best_cost)) {
        nearest = {r, c};
        best_distance = distance;
        best_cost = cost(r, c);
      }
    }
  }
  return nearest;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The cost of the move from `from` by (dr, dc) to a neighbour inside the grid, +inf where the
// move is not allowed (gridDijkstra()'s rule, which gridPathCost() walks too).
double moveCost(const Grid& cost, const MaskGrid& lethal, const Cell& from, int dr, int dc,
                double resolution, double distance_weight, const EdgeCost& edge_cost) {
  const int nr = from.row + dr, nc = from.col + dc;
  if (lethal(nr, nc)) return kInf;
  const bool diagonal = dr != 0 && dc != 0;
  if (diagonal && (lethal(from.row + dr, from.col) || lethal(from.row, from.col + dc))) {
    return kInf;  // no corner cutting
  }
  const double extra = edge_cost ? edge_cost(from, dr, dc) : 0.0;
  if (!(extra < kInf)) return kInf;
  const double step = diagonal ? resolution * std::sqrt(2.0) : resolution;
  const double here = cost(from.row, from.col);  // sums in double, not float
  return step * (0.5 * (here + cost(nr, nc)) + distance_weight + extra);
}

}  // namespace

double gridPathCost(const Grid& cost, const MaskGrid& lethal, const std::vector<Cell>& cells,
                    double resolution, double distance_weight, const EdgeCost& edge_cost) {
  if (lethal.rows() != cost.rows() || lethal.cols() != cost.cols()) {
    throw std::invalid_argument("gridPathCost: cost and lethal mask differ in shape");
  }
  const auto inside = [&](const Cell& c) {
    return c.row >= 0 && c.row < cost.rows() && c.col >= 0 && c.col < cost.cols();
  };
  if (cells.empty() || !inside(cells.front())) return kInf;
  double total = 0;
  for (std::size_t k = 1; k < cells.size(); ++k) {
    const int dr = cells[k].row - cells[k - 1].row, dc = cells[k].col - cells[k - 1].col;
    if (dr == 0 && dc == 0) continue;
    if (std::abs(dr) > 1 || std::abs(dc) > 1 || !inside(cells[k])) return kInf;
    total += moveCost(cost, lethal, cells[k - 1], dr, dc, resolution, distance_weight, edge_cost);
    if (!(total < kInf)) return kInf;
  }
  return total;
}

DijkstraResult gridDijkstra(const Grid& cost, const MaskGrid& lethal, const Cell& source,
                            double resolution, double distance_weight,
                            const std::vector<Cell>& targets, double tie_tolerance,
                            const EdgeCost& edge_cost, const std::vector<double>& target_offsets) {
  const int rows = static_cast<int>(cost.rows()), cols = static_cast<int>(cost.cols());
  if (lethal.rows() != rows || lethal.cols() != cols) {
    throw std::invalid_argument("gridDijkstra: cost and lethal mask differ in shape");
  }
  if (source.row < 0 || source.row >= rows || source.col < 0 || source.col >= cols) {
    throw std::invalid_argument("gridDijkstra: the source cell lies outside the grid");
  }
  if (!cost.allFinite() || (cost.size() > 0 && cost.minCoeff() < 0.f)) {
    throw std::invalid_argument("gridDijkstra: costs must be finite and non-negative");
  }
  if (!(resolution > 0) || !(distance_weight >= 0)) {
    throw std::invalid_argument("gridDijkstra: resolution must be > 0, distance_weight >= 0");
  }
  if (!target_offsets.empty() &&
      (target_offsets.size() != targets.size() ||
       !std::all_of(target_offsets.begin(), target_offsets.end(),
                    [](double o) { return o >= 0 && std::isfinite(o); }))) {
    throw std::invalid_argument(
        "gridDijkstra: target_offsets must be empty or one finite, non-negative value per target");
  }
  DijkstraResult out;
  out.source = source;
  out.cost = Eigen::MatrixXd::Constant(rows, cols, kInf);
  out.previous.assign(static_cast<std::size_t>(rows) * cols, -1);

  std::vector<char> settled(out.previous.size(), 0);
  // Per cell: the smallest offset of a target there, +inf where there is none.
  std::vector<double> offset(out.previous.size(), kInf);
  double least_offset = kInf;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const Cell& t = targets[k];
    if (t.row < 0 || t.row >= rows || t.col < 0 || t.col >= cols) continue;
    const double o = target_offsets.empty() ? 0.0 : target_offsets[k];
    double& here = offset[static_cast<std::size_t>(t.row) * cols + t.col];
    here = std::min(here, o);
    least_offset = std::min(least_offset, o);
  }
  // Once a target is settled, a cell still open at cost d scores at least d + least_offset as a
  // target: past best + tie_tolerance - least_offset none can tie the best settled one.
  double best = kInf;
  double stop_above = kInf;
  using Entry = std::pair<double, int>;  // (cost, flat index)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const int s = source.row * cols + source.col;
  out.cost(source.row, source.col) = 0.0;
  open.push({0.0, s});
  while (!open.empty()) {
    const auto [d, i] = open.top();
    if (d > stop_above) break;  // no remaining target can tie the cheapest one
    open.pop();
    if (settled[i]) continue;
    settled[i] = 1;
    ++out.settled;
    if (d + offset[i] < best) {
      best = d + offset[i];
      stop_above = best + tie_tolerance - least_offset;
    }
    const int r = i / cols, c = i % cols;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int nr = r + dr, nc = c + dc;
        if ((dr == 0 && dc == 0) || nr < 0 || nr >= rows || nc < 0 || nc >= cols) continue;
        const int j = nr * cols + nc;
        if (settled[j]) continue;
        const double move =
            moveCost(cost, lethal, {r, c}, dr, dc, resolution, distance_weight, edge_cost);
        if (!(move < kInf)) continue;
        const double next = d + move;
        if (next < out.cost(nr, nc)) {
          out.cost(nr, nc) = next;
          out.previous[j] = i;
          open.push({next, j});
        }
      }
    }
  }
  return out;
}

}  // namespace terp_local_planner
