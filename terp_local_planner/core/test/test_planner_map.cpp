// makePlannerMap(): the one door of every map into the planner (bindings, node, plugin).
#include <gtest/gtest.h>

#include <optional>
#include <stdexcept>

#include "terp_local_planner/planner_map.h"

namespace terp_local_planner {
namespace {

TEST(PlannerMap, RefusesWhatThePlannerCannotPlanOn) {
  const Grid cost = Grid::Zero(4, 4);
  const MaskGrid lethal = MaskGrid::Zero(4, 4);
  const CellMapping m = CellMapping::headingAligned(4, 0.5);
  EXPECT_NO_THROW(makePlannerMap(cost, lethal, m));
  EXPECT_THROW(makePlannerMap(Grid(), MaskGrid(), m), std::invalid_argument);
  EXPECT_THROW(makePlannerMap(cost, MaskGrid::Zero(4, 3), m), std::invalid_argument);
  EXPECT_THROW(makePlannerMap(cost, lethal, m, Grid::Zero(3, 4)), std::invalid_argument);
  EXPECT_THROW(makePlannerMap(cost, lethal, m, std::nullopt, MaskGrid::Zero(4, 4)),
               std::invalid_argument);
  CellMapping skew = m;
  skew.col_step = m.row_step;
  EXPECT_THROW(makePlannerMap(cost, lethal, skew), std::invalid_argument);
  CellMapping stretched = m;
  stretched.col_step *= 2.0;
  EXPECT_THROW(makePlannerMap(cost, lethal, stretched), std::invalid_argument);
}

}  // namespace
}  // namespace terp_local_planner
