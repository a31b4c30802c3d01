#include "terp_costmap_layer/attention_model.h"

#include <sstream>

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

namespace {

// A TorchScript file E_N -> A on an n x n grid.
class TorchScriptAttention : public AttentionModel {
 public:
  TorchScriptAttention(const std::string& path, int n, int threads)
      : n_(n), module_(path, contract(n), threads) {}

  Grid compute(const Grid& normalized_elevation) override {
    if (normalized_elevation.rows() != n_ || normalized_elevation.cols() != n_) {
      throw std::invalid_argument("TorchScriptAttention: input is " +
                                  std::to_string(normalized_elevation.rows()) + " x " +
                                  std::to_string(normalized_elevation.cols()) + ", model expects " +
                                  std::to_string(n_) + " x " + std::to_string(n_));
    }
    const std::vector<float> a = module_.run(normalized_elevation.data());
    return Eigen::Map<const Grid>(a.data(), n_, n_);
  }

  std::string description() const override { return "TorchScript '" + module_.path() + "'"; }

 private:
  static terp_common::TorchScriptContract contract(int n) {
    std::ostringstream s;
    s << "expected a TorchScript module mapping E_N, float32 of shape (1, 1, " << n << ", " << n
      << "), to A of shape (1, " << n << ", " << n << ")";
    terp_common::TorchScriptContract c;
    c.what = "attention model";
    c.input_name = "input";
    c.input_shape = {1, 1, n, n};
    c.output_ok = [n](const std::vector<std::int64_t>& shape) {  // (1, n, n), (1, 1, n, n), (n, n)
      return terp_common::elementCount(shape) == std::int64_t{n} * n && shape.size() >= 2 &&
             shape.back() == n && shape[shape.size() - 2] == n;
    };
    c.expectation = s.str();
    return c;
  }

  int n_;
  terp_common::TorchScriptModule module_;
};

}  // namespace

std::unique_ptr<AttentionModel> loadTorchScriptAttention(const std::string& path, int grid_size,
                                                         int threads) {
  return std::make_unique<TorchScriptAttention>(path, grid_size, threads);
}

std::unique_ptr<AttentionModel> makeAttentionModel(const AttentionParams& params, int grid_size) {
  params.validate();
  if (params.attention_model == "uniform") return std::make_unique<UniformAttention>();
  return loadTorchScriptAttention(params.attention_model, grid_size, params.attention_threads);
}

}  // namespace terp_costmap_layer
