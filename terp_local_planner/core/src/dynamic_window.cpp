#include "terp_local_planner/dynamic_window.h"

#include <algorithm>

namespace terp_local_planner {

std::vector<std::pair<double, double>> dynamicWindowSamples(double v, double omega,
                                                            const VelocityParams& p) {
  const double v_lo = std::clamp(v - p.acc_v * p.control_period, p.min_v, p.max_v);
  const double v_hi = std::clamp(v + p.acc_v * p.control_period, p.min_v, p.max_v);
  const double w_lo = std::clamp(omega - p.acc_omega * p.control_period, -p.max_omega, p.max_omega);
  const double w_hi = std::clamp(omega + p.acc_omega * p.control_period, -p.max_omega, p.max_omega);
  std::vector<std::pair<double, double>> out;
  out.reserve(static_cast<std::size_t>(p.numSamples()));
  for (int i = 0; i < p.v_samples; ++i) {
    const double sv = v_lo + (v_hi - v_lo) * i / (p.v_samples - 1);
    for (int j = 0; j < p.omega_samples; ++j) {
      out.emplace_back(sv, w_lo + (w_hi - w_lo) * j / (p.omega_samples - 1));
    }
  }
  return out;
}

}  // namespace terp_local_planner
