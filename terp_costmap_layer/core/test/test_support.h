// Shared by the gtests: fixture paths, the plain-text golden grids written by
// terp_training.gridio.save_grid(), and skipping tests that need libtorch.
#pragma once

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "terp_costmap_layer/attention_model.h"
#include "terp_costmap_layer/grid.h"

/// Skips the current test when the core was built without libtorch.
#define REQUIRE_TORCH()                                                                        \
  if (!::terp_costmap_layer::torchScriptSupported()) GTEST_SKIP() << "built without libtorch"; \
  static_assert(true, "")

namespace terp_costmap_layer::test {

inline std::string fixturePath(const std::string& name) {
  return std::string(TERP_FIXTURE_DIR) + "/" + name;
}

/// Rows of whitespace-separated numbers; '#' lines are comments. A 1-D file is one row.
inline Grid readGrid(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open golden file " + path);
  std::vector<std::vector<float>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    rows.emplace_back();
    float v;
    while (s >> v) rows.back().push_back(v);
  }
  if (rows.empty()) throw std::runtime_error("golden file " + path + " has no rows");
  Grid g(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != rows[0].size()) throw std::runtime_error("ragged golden file " + path);
    for (std::size_t c = 0; c < rows[r].size(); ++c) g(r, c) = rows[r][c];
  }
  return g;
}

}  // namespace terp_costmap_layer::test
