#include "terp_local_planner/velocity_policy.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "terp_common/torchscript_module.h"

namespace terp_local_planner {

int executedRow(const std::vector<char>& feasible, int row) {
  if (row >= 0 && row < static_cast<int>(feasible.size()) && feasible[row]) return row;
  const auto first = std::find(feasible.begin(), feasible.end(), char{1});  // the classic row
  return first == feasible.end() ? -1 : static_cast<int>(first - feasible.begin());
}

int bestFeasibleRow(const std::vector<float>& logits, const std::vector<char>& feasible) {
  if (logits.size() != feasible.size()) return -1;
  int best = -1;
  for (int row = 0; row < static_cast<int>(logits.size()); ++row) {
    // Comparisons with NaN are false: a NaN logit is taken only while no number has been.
    if (feasible[row] && (best < 0 || logits[row] > logits[best] ||
                          (std::isnan(logits[best]) && !std::isnan(logits[row])))) {
      best = row;
    }
  }
  return best;
}

int ClassicDwaPolicy::choose(const DwaRlObservation& o) {
  return executedRow(o.feasible, -1);
}

namespace {

// A TorchScript file observation -> logits; the feasible row with the highest logit.
class TorchScriptPolicy : public VelocityPolicy {
 public:
  TorchScriptPolicy(const std::string& path, int samples, int frames, int threads)
      : samples_(samples), frames_(frames), module_(path, contract(samples, frames), threads) {}

  int choose(const DwaRlObservation& o) override {
    if (o.samples != samples_ || o.frames != frames_) {
      throw std::invalid_argument("TorchScriptPolicy: observation shape differs from the model's");
    }
    return bestFeasibleRow(module_.run(o.data.data()), o.feasible);
  }

  std::string description() const override { return "TorchScript '" + module_.path() + "'"; }

 private:
  static terp_common::TorchScriptContract contract(int samples, int frames) {
    std::ostringstream s;
    s << "expected a TorchScript module mapping the DWA-RL observation, float32 of shape (1, "
      << samples << ", " << frames << ", " << kObservationFeatures << "), to logits of shape (1, "
      << samples << ")";
    terp_common::TorchScriptContract c;
    c.what = "velocity policy";
    c.input_name = "observation";
    c.input_shape = {1, samples, frames, kObservationFeatures};
    c.output_ok = [samples](const std::vector<std::int64_t>& shape) {
      return terp_common::elementCount(shape) == samples;
    };
    c.expectation = s.str();
    return c;
  }

  int samples_, frames_;
  terp_common::TorchScriptModule module_;
};

}  // namespace

std::unique_ptr<VelocityPolicy> loadTorchScriptPolicy(const std::string& path, int samples,
                                                      int frames, int threads) {
  return std::make_unique<TorchScriptPolicy>(path, samples, frames, threads);
}

}  // namespace terp_local_planner
