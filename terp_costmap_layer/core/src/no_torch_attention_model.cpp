// Built instead of torch_attention_model.cpp when libtorch is not found.
#include "terp_costmap_layer/attention_model.h"

namespace terp_costmap_layer {

bool torchScriptSupported() {
  return false;
}

std::unique_ptr<AttentionModel> loadTorchScriptAttention(const std::string& path, int, int) {
  throw ModelLoadError("cannot load attention model '" + path +
                       "': this build of terp has no libtorch (configure with Torch available)");
}

}  // namespace terp_costmap_layer
