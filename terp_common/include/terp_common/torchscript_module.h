// The one door to libtorch: a TorchScript module mapping one float32 tensor to one float32
// tensor, on the CPU. torchscript_module.cpp is the only file of the project that includes
// libtorch; the attention model and the velocity policy are built on this class, so the cores,
// their tests and the ROS adapters compile without libtorch's headers, and only the shared
// library terp_torchscript links it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "terp_common/errors.h"

namespace terp_common {

/// What a model file must be; the strings go into every ModelLoadError about it.
struct TorchScriptContract {
  std::string what;                       ///< the model's role, e.g. "attention model"
  std::string input_name;                 ///< what the input is called, e.g. "observation"
  std::vector<std::int64_t> input_shape;  ///< the shape of every input
  /// Whether an output of this shape is acceptable.
  std::function<bool(const std::vector<std::int64_t>& shape)> output_ok;
  std::string expectation;  ///< e.g. "expected a TorchScript module mapping ... to ..."
};

/// Whether this build links libtorch (TorchScript files can be loaded).
bool torchScriptSupported();

/// "[1, 8, 40, 40]": a tensor shape as it appears in messages.
std::string formatShape(const std::vector<std::int64_t>& shape);

/// The number of elements of a tensor of `shape` (1 for a scalar).
std::int64_t elementCount(const std::vector<std::int64_t>& shape);

/// Call order: construct (loads and checks the file), then run() any number of times. Not
/// thread-safe; `threads` sets libtorch's intra-op thread count, a process-wide setting.
class TorchScriptModule {
 public:
  /// Loads `path` and runs forward passes on zeros: the first checks the output shape, and
  /// together they warm the graph executor up (its profiling and optimising calls). Throws
  /// ModelLoadError naming the file and the contract when the file is missing, is not TorchScript,
  /// fails on zeros, or returns an unacceptable shape; also when this build has no libtorch.
  TorchScriptModule(const std::string& path, TorchScriptContract contract, int threads = 1);
  ~TorchScriptModule();
  TorchScriptModule(const TorchScriptModule&) = delete;
  TorchScriptModule& operator=(const TorchScriptModule&) = delete;

  /// The output for `input` (contract.input_shape elements, row-major, float32), row-major.
  /// Throws ModelLoadError if the output is not a tensor of an acceptable shape, and whatever
  /// libtorch throws (a std::exception) if the forward pass fails.
  std::vector<float> run(const float* input) const;
  const std::string& path() const { return path_; }

 private:
  class Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terp_common
