// The last step of the velocity stage: which row of the DWA-RL observation to execute.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "terp_local_planner/dwa_rl_observation.h"

namespace terp_local_planner {

/// The row the stage executes when a policy picks `row` (sorted order): `row` when it is
/// feasible, else the classic choice (the first feasible row); -1, a stop, when none is feasible.
/// The one safety rule for the planner and the training env: a policy is never trusted with it.
int executedRow(const std::vector<char>& feasible, int row);

/// The decision rule of a learnt policy, the one rule of deployment, training's evaluations and
/// the model card: the feasible row with the highest logit (the first of equal ones); -1 when no
/// row is feasible or the sizes differ. A NaN logit never wins over a number.
int bestFeasibleRow(const std::vector<float>& logits, const std::vector<char>& feasible);

/// Picks a row of the observation. Called only with at least one feasible row; must return a
/// feasible row.
class VelocityPolicy {
 public:
  virtual ~VelocityPolicy() = default;
  virtual int choose(const DwaRlObservation& observation) = 0;
  virtual std::string description() const = 0;
};

/// The classic DWA choice: the feasible row of least total cost (the first feasible row).
class ClassicDwaPolicy : public VelocityPolicy {
 public:
  int choose(const DwaRlObservation& observation) override;
  std::string description() const override { return "classic DWA (least total cost)"; }
};

/// Loads a TorchScript module mapping a float32 observation (1, samples, frames, 5) to logits
/// (1, samples); the stage takes bestFeasibleRow() of its logits. Throws
/// terp_common::ModelLoadError (missing, corrupt, wrong shapes, or no libtorch in this build)
/// naming the file.
std::unique_ptr<VelocityPolicy> loadTorchScriptPolicy(const std::string& path, int samples,
                                                      int frames, int threads = 1);

}  // namespace terp_local_planner
