// Dijkstra's algorithm on an 8-connected cost grid: the cumulative cost of reaching each cell
// from the robot (paper Sec. IV-D, "cost((i, j)) ... by trajectories computed by Dijkstra").
#pragma once

#include <functional>
#include <vector>

#include "terp_common/grid.h"

namespace terp_local_planner {

using terp_common::Cell;
using terp_common::CellMapping;
using terp_common::Grid;
using terp_common::MaskGrid;

/// Cumulative costs from one source cell. `cost(r, c)` is +inf where unreachable.
struct DijkstraResult {
  Cell source;
  Eigen::MatrixXd cost;       ///< [cost x m] row-major indexing as the input grid
  std::vector<int> previous;  ///< flat index (row * cols + col) of the predecessor, -1 if none
  std::size_t settled = 0;    ///< cells taken off the queue with their final cost: the work done
  /// The cells from the source to `target`, both included; empty if unreachable.
  std::vector<Cell> pathTo(const Cell& target) const;
  /// The reachable cell nearest to `target` (fractional (row, col), anywhere), ties to the
  /// cheaper; (-1, -1) when nothing is reachable. Exact only where the search was exhaustive.
  Cell nearestReachable(const Eigen::Vector2d& target) const;
};

/// Runs Dijkstra from `source` over the 8-connected grid. Moving between neighbours a and b costs
///   step * ((C(a) + C(b)) / 2 + distance_weight),  step = resolution or resolution * sqrt(2),
/// so a path's cost is the line integral of (C + distance_weight) along it [cost x m].
/// Lethal cells are never entered (the source itself may be lethal: the robot can leave it), and
/// a diagonal step is not taken past a lethal cell (no cutting the corner of a lethal region).
/// If `targets` is not empty, the search stops as soon as no further target can score within
/// `tie_tolerance` of the best one, a target's score being its cost plus its entry of
/// `target_offsets` (one per target, >= 0; empty: all 0): the best target and every target tying
/// it are exact; other cells hold upper bounds or +inf. If no target is reachable the search is
/// exhaustive, so every cost is exact. With no targets the search is always exhaustive.
/// `edge_cost`, if given, adds its value to (C + distance_weight) for the move from `from` by
/// (dr, dc), per metre; +inf forbids the move (e.g. a heading the robot would tip at).
/// Throws std::invalid_argument for mismatched shapes, a source outside the grid, negative or
/// non-finite costs or offsets, or target_offsets neither empty nor one per target.
using EdgeCost = std::function<double(const Cell& from, int dr, int dc)>;
DijkstraResult gridDijkstra(const Grid& cost, const MaskGrid& lethal, const Cell& source,
                            double resolution, double distance_weight,
                            const std::vector<Cell>& targets = {}, double tie_tolerance = 0.0,
                            const EdgeCost& edge_cost = nullptr,
                            const std::vector<double>& target_offsets = {});

/// The cost of walking `cells` (each an 8-neighbour of the one before, or the same cell) by
/// gridDijkstra()'s moves: the same step cost, edge cost and rules (no lethal cell after the
/// first, no cut corner). +inf where a move is not allowed, a cell lies outside the grid or two
/// cells are not neighbours; 0 for a single cell. Throws std::invalid_argument for mismatched
/// shapes. A path gridDijkstra() found costs what the search says it does.
double gridPathCost(const Grid& cost, const MaskGrid& lethal, const std::vector<Cell>& cells,
                    double resolution, double distance_weight, const EdgeCost& edge_cost = nullptr);

}  // namespace terp_local_planner
