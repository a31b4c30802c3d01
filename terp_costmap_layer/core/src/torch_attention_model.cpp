// The only translation unit that includes libtorch (STYLE rule 5): it compiles slowly, and the
// rest of the core stays buildable and testable without it.
#include <ATen/Parallel.h>
#include <torch/script.h>

#include <filesystem>
#include <sstream>

#include "terp_costmap_layer/attention_model.h"

namespace terp_costmap_layer {

namespace {

std::string contract(int n) {
  std::ostringstream s;
  s << "expected a TorchScript module mapping E_N, float32 of shape (1, 1, " << n << ", " << n
    << "), to A of shape (1, " << n << ", " << n << ")";
  return s.str();
}

std::string firstLine(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

class TorchScriptAttention : public AttentionModel {
 public:
  TorchScriptAttention(const std::string& path, int grid_size, int threads)
      : path_(path), n_(grid_size) {
    if (!std::filesystem::is_regular_file(path)) {
      throw ModelLoadError("attention model '" + path + "' does not exist; " + contract(n_));
    }
    at::set_num_threads(threads);
    try {
      module_ = torch::jit::load(path, torch::kCPU);
    } catch (const c10::Error& e) {
      throw ModelLoadError("attention model '" + path + "' is not a loadable TorchScript file (" +
                           firstLine(e.what()) + "); " + contract(n_));
    }
    module_.eval();
    // One forward pass on zeros checks the shapes (and warms the graph executor up).
    try {
      run(Grid::Zero(n_, n_));
    } catch (const ModelLoadError&) {
      throw;
    } catch (const std::exception& e) {  // c10::Error, or the interpreter's own errors
      throw ModelLoadError("attention model '" + path + "' failed on a zero input (" +
                           firstLine(e.what()) + "); " + contract(n_));
    }
  }

  Grid compute(const Grid& normalized_elevation) override {
    if (normalized_elevation.rows() != n_ || normalized_elevation.cols() != n_) {
      throw std::invalid_argument("TorchScriptAttention: input is " +
                                  std::to_string(normalized_elevation.rows()) + " x " +
                                  std::to_string(normalized_elevation.cols()) + ", model expects " +
                                  std::to_string(n_) + " x " + std::to_string(n_));
    }
    return run(normalized_elevation);
  }

  std::string description() const override { return "TorchScript '" + path_ + "'"; }

 private:
  Grid run(const Grid& input) {
    c10::InferenceMode guard;
    // from_blob does not copy: `input` outlives the forward pass.
    const at::Tensor x =
        torch::from_blob(const_cast<float*>(input.data()), {1, 1, n_, n_}, torch::kFloat32);
    const c10::IValue out = module_.forward({x});
    if (!out.isTensor()) {
      throw ModelLoadError("attention model '" + path_ + "' returned a non-tensor; " +
                           contract(n_));
    }
    const at::Tensor a = out.toTensor().to(torch::kFloat32).contiguous();
    const auto sizes = a.sizes();
    if (a.numel() != n_ * n_ || sizes.size() < 2 || sizes[sizes.size() - 1] != n_ ||
        sizes[sizes.size() - 2] != n_) {
      std::ostringstream s;
      s << "attention model '" << path_ << "' returned shape " << sizes << "; " << contract(n_);
      throw ModelLoadError(s.str());
    }
    return Eigen::Map<const Grid>(a.data_ptr<float>(), n_, n_);
  }

  std::string path_;
  int n_;
  torch::jit::Module module_;
};

}  // namespace

bool torchScriptSupported() {
  return true;
}

std::unique_ptr<AttentionModel> loadTorchScriptAttention(const std::string& path, int grid_size,
                                                         int threads) {
  return std::make_unique<TorchScriptAttention>(path, grid_size, threads);
}

}  // namespace terp_costmap_layer
