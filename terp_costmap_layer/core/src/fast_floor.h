// floor() to an integer without a libm call (x86-64's baseline has no SSE4.1 round instruction,
// and the voxel filter and the key computations floor three coordinates per point).
#pragma once

#include <cstdint>

namespace terp_costmap_layer {

/// std::floor(v) as an integer, for |v| < 2^63 (exact: truncation, then one down for negative
/// non-integers).
template <class Real>
inline std::int64_t floorToInt(Real v) {
  const auto t = static_cast<std::int64_t>(v);
  return t - (v < static_cast<Real>(t) ? 1 : 0);
}

}  // namespace terp_costmap_layer
