// The only translation unit of the project that includes libtorch (see torchscript_module.h).
#include <ATen/Parallel.h>
#include <torch/script.h>

#include <filesystem>

#include "terp_common/torchscript_module.h"

namespace terp_common {

namespace {

constexpr int kWarmupRuns = 3;

std::string firstLine(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

}  // namespace

class TorchScriptModule::Impl {
 public:
  Impl(const std::string& path, TorchScriptContract contract)
      : path_(path), contract_(std::move(contract)) {
    try {
      module_ = torch::jit::load(path, torch::kCPU);
    } catch (const c10::Error& e) {
      throw ModelLoadError(contract_.what + " '" + path + "' is not a loadable TorchScript file (" +
                           firstLine(e.what()) + "); " + contract_.expectation);
    }
    module_.eval();
  }

  std::vector<float> run(const float* input) {
    c10::InferenceMode guard;
    // from_blob does not copy: `input` outlives the forward pass.
    const at::Tensor x =
        torch::from_blob(const_cast<float*>(input), contract_.input_shape, torch::kFloat32);
    const c10::IValue out = module_.forward({x});
    if (!out.isTensor()) {
      throw ModelLoadError(contract_.what + " '" + path_ + "' returned a non-tensor; " +
                           contract_.expectation);
    }
    const at::Tensor y = out.toTensor().to(torch::kFloat32).contiguous();
    const std::vector<std::int64_t> shape(y.sizes().begin(), y.sizes().end());
    if (!contract_.output_ok(shape)) {
      throw ModelLoadError(contract_.what + " '" + path_ + "' returned shape " +
                           formatShape(shape) + "; " + contract_.expectation);
    }
    const float* data = y.data_ptr<float>();
    return std::vector<float>(data, data + y.numel());
  }

  const TorchScriptContract& contract() const { return contract_; }

 private:
  std::string path_;
  TorchScriptContract contract_;
  torch::jit::Module module_;
};

bool torchScriptSupported() {
  return true;
}

TorchScriptModule::TorchScriptModule(const std::string& path, TorchScriptContract contract,
                                     int threads)
    : path_(path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw ModelLoadError(contract.what + " '" + path + "' does not exist; " + contract.expectation);
  }
  at::set_num_threads(threads);
  impl_ = std::make_unique<Impl>(path, std::move(contract));
  const TorchScriptContract& c = impl_->contract();
  const std::vector<float> zeros(static_cast<std::size_t>(elementCount(c.input_shape)), 0.f);
  try {
    // The graph executor profiles the first call and builds its optimised graph on the second
    // (a few ms each, 30x a later call for the attention model): both happen here, not in the
    // first control cycles.
    for (int i = 0; i < kWarmupRuns; ++i) impl_->run(zeros.data());
  } catch (const ModelLoadError&) {
    throw;
  } catch (const std::exception& e) {  // c10::Error, or the interpreter's own errors
    throw ModelLoadError(c.what + " '" + path + "' failed on a zero " + c.input_name + " (" +
                         firstLine(e.what()) + "); " + c.expectation);
  }
}

TorchScriptModule::~TorchScriptModule() = default;

std::vector<float> TorchScriptModule::run(const float* input) const {
  return impl_->run(input);
}

}  // namespace terp_common
