// The attention mask A (paper Eq. 7) behind one interface. TorchScript files are run through
// terp_common's TorchScriptModule, the project's one door to libtorch.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "terp_common/errors.h"
#include "terp_common/torchscript_module.h"
#include "terp_costmap_layer/grid.h"
#include "terp_costmap_layer/params.h"

namespace terp_costmap_layer {

/// Maps the normalised elevation E_N (n x n, [m]) to the attention mask A (n x n, dimensionless,
/// non-negative for the shipped networks). Implementations are not required to be thread-safe.
class AttentionModel {
 public:
  virtual ~AttentionModel() = default;
  /// A for one frame. `normalized_elevation` is n x n with n the model's grid size.
  virtual Grid compute(const Grid& normalized_elevation) = 0;
  /// One line for logs: the kind of model and, for files, the path.
  virtual std::string description() const = 0;
};

/// A = 1 everywhere: "TERP without attention" (paper Sec. V-D), where C = E_N.
class UniformAttention : public AttentionModel {
 public:
  Grid compute(const Grid& normalized_elevation) override;
  std::string description() const override { return "uniform (no attention)"; }
};

/// A fixed mask regardless of input (tests, and replaying a recorded mask).
class FixedAttention : public AttentionModel {
 public:
  explicit FixedAttention(Grid mask) : mask_(std::move(mask)) {}
  /// Throws std::invalid_argument if the input's shape differs from the mask's.
  Grid compute(const Grid& normalized_elevation) override;
  std::string description() const override { return "fixed mask"; }

 private:
  Grid mask_;
};

using terp_common::ModelLoadError;
using terp_common::torchScriptSupported;

/// Loads a TorchScript module mapping a float32 tensor E_N of shape (1, 1, n, n) to A with n x n
/// elements (shape (1, n, n), (1, 1, n, n) or (n, n)). The file is checked at load by one forward
/// pass on zeros. `threads` sets libtorch's intra-op thread count (process-wide).
/// Throws ModelLoadError if the file is missing, is not TorchScript, or has the wrong shapes.
std::unique_ptr<AttentionModel> loadTorchScriptAttention(const std::string& path, int grid_size,
                                                         int threads = 1);

/// The model named by params.attention_model: "uniform" or a TorchScript file.
std::unique_ptr<AttentionModel> makeAttentionModel(const AttentionParams& params, int grid_size);

}  // namespace terp_costmap_layer
