// The planner core's only translation unit that includes libtorch (STYLE rule 5).
#include <ATen/Parallel.h>
#include <torch/script.h>

#include <filesystem>
#include <limits>
#include <sstream>

#include "terp_costmap_layer/attention_model.h"  // ModelLoadError
#include "terp_local_planner/velocity_stage.h"

namespace terp_local_planner {

namespace {

using terp_costmap_layer::ModelLoadError;

std::string firstLine(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

class TorchScriptPolicy : public VelocityPolicy {
 public:
  TorchScriptPolicy(const std::string& path, int samples, int frames, int threads)
      : path_(path), samples_(samples), frames_(frames) {
    if (!std::filesystem::is_regular_file(path)) {
      throw ModelLoadError("velocity policy '" + path + "' does not exist; " + contract());
    }
    at::set_num_threads(threads);
    try {
      module_ = torch::jit::load(path, torch::kCPU);
    } catch (const c10::Error& e) {
      throw ModelLoadError("velocity policy '" + path + "' is not a loadable TorchScript file (" +
                           firstLine(e.what()) + "); " + contract());
    }
    module_.eval();
    DwaRlObservation probe;
    probe.samples = samples_;
    probe.frames = frames_;
    probe.data.assign(static_cast<std::size_t>(samples_) * frames_ * kObservationFeatures, 0.f);
    try {
      logits(probe);
    } catch (const ModelLoadError&) {
      throw;
    } catch (const std::exception& e) {  // c10::Error, or the interpreter's own errors
      throw ModelLoadError("velocity policy '" + path + "' failed on a zero observation (" +
                           firstLine(e.what()) + "); " + contract());
    }
  }

  int choose(const DwaRlObservation& o) override {
    const at::Tensor l = logits(o);
    const float* v = l.data_ptr<float>();
    int best = -1;
    float best_logit = -std::numeric_limits<float>::infinity();
    for (int row = 0; row < o.samples; ++row) {  // infeasible rows are masked out
      if (o.feasible[row] && (best < 0 || v[row] > best_logit)) {
        best = row;
        best_logit = v[row];
      }
    }
    return best;
  }

  std::string description() const override { return "TorchScript '" + path_ + "'"; }

 private:
  std::string contract() const {
    std::ostringstream s;
    s << "expected a TorchScript module mapping the DWA-RL observation, float32 of shape (1, "
      << samples_ << ", " << frames_ << ", " << kObservationFeatures << "), to logits of shape (1, "
      << samples_ << ")";
    return s.str();
  }

  at::Tensor logits(const DwaRlObservation& o) {
    if (o.samples != samples_ || o.frames != frames_) {
      throw std::invalid_argument("TorchScriptPolicy: observation shape differs from the model's");
    }
    c10::InferenceMode guard;
    const at::Tensor x =
        torch::from_blob(const_cast<float*>(o.data.data()),
                         {1, samples_, frames_, kObservationFeatures}, torch::kFloat32);
    const c10::IValue out = module_.forward({x});
    if (!out.isTensor()) {
      throw ModelLoadError("velocity policy '" + path_ + "' returned a non-tensor; " + contract());
    }
    at::Tensor l = out.toTensor().to(torch::kFloat32).contiguous();
    if (l.numel() != samples_) {
      std::ostringstream s;
      s << "velocity policy '" << path_ << "' returned shape " << l.sizes() << "; " << contract();
      throw ModelLoadError(s.str());
    }
    return l;
  }

  std::string path_;
  int samples_, frames_;
  torch::jit::Module module_;
};

}  // namespace

std::unique_ptr<VelocityPolicy> loadTorchScriptPolicy(const std::string& path, int samples,
                                                      int frames, int threads) {
  return std::make_unique<TorchScriptPolicy>(path, samples, frames, threads);
}

}  // namespace terp_local_planner
