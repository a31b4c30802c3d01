#include "terp_local_planner/planner_map.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace terp_local_planner {

namespace {

std::string shape(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + " x " + std::to_string(cols);
}

template <class G>
void requireShape(const G& g, const Grid& cost, const char* name) {
  if (g.rows() != cost.rows() || g.cols() != cost.cols()) {
    throw std::invalid_argument(std::string(name) + " is " + shape(g.rows(), g.cols()) +
                                ", the cost " + shape(cost.rows(), cost.cols()));
  }
}

}  // namespace

PlannerMap makePlannerMap(Grid cost, MaskGrid lethal, const CellMapping& mapping,
                          std::optional<Grid> elevation, std::optional<MaskGrid> observed) {
  if (cost.size() == 0) throw std::invalid_argument("the cost grid is empty");
  requireShape(lethal, cost, "the lethal mask");
  if (!cost.allFinite()) throw std::invalid_argument("the cost has a NaN or infinite cell");
  if (cost.minCoeff() < 0.f) throw std::invalid_argument("the cost has a negative cell");
  if (elevation) {
    requireShape(*elevation, cost, "the elevation");
    if (!elevation->allFinite()) {
      throw std::invalid_argument("the elevation has a NaN or infinite cell");
    }
  }
  if (observed) {
    if (!elevation) throw std::invalid_argument("an observed mask came without an elevation");
    requireShape(*observed, cost, "the observed mask");
  }
  const double r = mapping.row_step.norm(), c = mapping.col_step.norm();
  if (!mapping.origin.allFinite() || !mapping.row_step.allFinite() ||
      !mapping.col_step.allFinite() || !(r > 0) || std::abs(r - c) > 1e-9 * r ||
      std::abs(mapping.row_step.dot(mapping.col_step)) > 1e-9 * r * r) {
    throw std::invalid_argument(
        "the cell mapping is not a grid of square cells (steps of equal, positive length at "
        "right angles)");
  }
  return {std::move(cost), std::move(lethal), mapping, std::move(elevation), std::move(observed)};
}

}  // namespace terp_local_planner
