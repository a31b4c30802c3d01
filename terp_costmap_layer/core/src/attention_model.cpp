#include "terp_costmap_layer/attention_model.h"

namespace terp_costmap_layer {

Grid UniformAttention::compute(const Grid& normalized_elevation) {
  return Grid::Ones(normalized_elevation.rows(), normalized_elevation.cols());
}

Grid FixedAttention::compute(const Grid& normalized_elevation) {
  if (normalized_elevation.rows() != mask_.rows() || normalized_elevation.cols() != mask_.cols()) {
    throw std::invalid_argument("FixedAttention: input shape differs from the mask's");
  }
  return mask_;
}

std::unique_ptr<AttentionModel> makeAttentionModel(const AttentionParams& params, int grid_size) {
  params.validate();
  if (params.attention_model == "uniform") return std::make_unique<UniformAttention>();
  return loadTorchScriptAttention(params.attention_model, grid_size, params.attention_threads);
}

}  // namespace terp_costmap_layer
