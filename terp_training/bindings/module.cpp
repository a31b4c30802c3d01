// The _terp_core module: the one door between Python and the C++ cores (numpy in, numpy out),
// so training, evaluation and the robot run the same code.
#include <pybind11/pybind11.h>

#include "terp_common/param_fields.h"
#include "terp_costmap_layer/attention_model.h"

namespace terp_bindings {
void bindCostmap(pybind11::module_& m);
void bindPlanner(pybind11::module_& m);
void bindSim(pybind11::module_& m);
}  // namespace terp_bindings

PYBIND11_MODULE(_terp_core, m) {
  m.doc() =
      "TERP C++ cores (cost-map and local planner). Grids are n x n, row-major, robot at cell "
      "(n/2, n/2), row index decreasing straight ahead and column index decreasing to the left.";
  pybind11::register_exception<terp_common::ParameterError>(m, "ParameterError", PyExc_ValueError);
  pybind11::register_exception<terp_common::ModelLoadError>(m, "ModelLoadError",
                                                            PyExc_RuntimeError);
  terp_bindings::bindCostmap(m);
  terp_bindings::bindPlanner(m);
  terp_bindings::bindSim(m);
}
