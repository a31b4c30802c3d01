// Built instead of torch_velocity_policy.cpp when libtorch is not found.
#include "terp_costmap_layer/attention_model.h"  // ModelLoadError
#include "terp_local_planner/velocity_stage.h"

namespace terp_local_planner {

std::unique_ptr<VelocityPolicy> loadTorchScriptPolicy(const std::string& path, int, int, int) {
  throw terp_costmap_layer::ModelLoadError(
      "cannot load velocity policy '" + path +
      "': this build of terp has no libtorch (configure with Torch available)");
}

}  // namespace terp_local_planner
