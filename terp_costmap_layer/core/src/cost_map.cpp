#include "terp_costmap_layer/cost_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace terp_costmap_layer {

CostMap computeCostMap(const Grid& normalized_elevation, const Grid& gradient,
                       const Grid& attention, const CostParams& params) {
  const auto same_shape = [&](const Grid& g) {
    return g.rows() == normalized_elevation.rows() && g.cols() == normalized_elevation.cols();
  };
  if (!same_shape(attention) || !same_shape(gradient)) {
    throw std::invalid_argument("computeCostMap: E_N, G and A differ in shape");
  }
  if (!normalized_elevation.allFinite() || !gradient.allFinite() || !attention.allFinite()) {
    throw std::invalid_argument("computeCostMap: E_N, G or A contains NaN or infinity");
  }
  CostMap out;
  if (normalized_elevation.size() == 0) return out;
  const float slope_weight = static_cast<float>(params.slope_weight);
  if (params.costForm() == CostForm::kAuthors) {
    out.raw = (normalized_elevation.array() + slope_weight * gradient.array()) * attention.array();
  } else {
    const float mean_abs = attention.cwiseAbs().mean();
    const float scale = mean_abs > 0.f ? 1.f / mean_abs : 1.f;
    out.raw = (normalized_elevation.array() - normalized_elevation.minCoeff() +
               slope_weight * gradient.array()) *
              attention.array() * scale;
  }
  const float lo = out.raw.minCoeff();
  const float span = std::max(out.raw.maxCoeff() - lo, static_cast<float>(params.min_cost_span));
  out.scaled = span > 0.f ? Grid((out.raw.array() - lo) * (100.f / span))
                          : Grid::Zero(out.raw.rows(), out.raw.cols());
  out.lethal = out.scaled.array() > static_cast<float>(params.c_max);
  return out;
}

CostGrid toCostmapValues(const CostMap& cost, const MaskGrid& observed, const CostParams& params) {
  if (observed.rows() != cost.scaled.rows() || observed.cols() != cost.scaled.cols()) {
    throw std::invalid_argument("toCostmapValues: observed mask and cost-map differ in shape");
  }
  const bool unknown_as_no_info = params.unknownCellPolicy() == UnknownCellPolicy::kNoInformation;
  const float per_unit =
      params.c_max > 0 ? static_cast<float>(costmap_values::kMaxTraversable / params.c_max) : 0.f;
  CostGrid out(cost.scaled.rows(), cost.scaled.cols());
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    if (unknown_as_no_info && !observed.data()[i]) {
      out.data()[i] = costmap_values::kNoInformation;
    } else if (cost.lethal.data()[i]) {
      out.data()[i] = costmap_values::kLethal;
    } else {
      const float v = std::round(cost.scaled.data()[i] * per_unit);
      out.data()[i] = static_cast<std::uint8_t>(
          std::clamp(v, 0.f, static_cast<float>(costmap_values::kMaxTraversable)));
    }
  }
  return out;
}

WorldCostWindow resampleToWorld(const CostGrid& values, const GridGeometry& geometry,
                                const RobotPose& pose, double target_origin_x,
                                double target_origin_y, double target_resolution) {
  if (!(target_resolution > 0) || !pose.isFinite() || values.rows() != geometry.size ||
      values.cols() != geometry.size) {
    throw std::invalid_argument("resampleToWorld: bad resolution, pose or grid shape");
  }
  // The heading-aligned square spans [-(n/2 - 0.5), n/2 + 0.5] cells ahead/left of the robot.
  const double ahead_max = (geometry.centre() + 0.5) * geometry.resolution;
  const double ahead_min = -(geometry.size - geometry.centre() - 0.5) * geometry.resolution;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
  for (double f : {ahead_min, ahead_max}) {
    for (double l : {ahead_min, ahead_max}) {
      const double x = pose.x + c * f - s * l, y = pose.y + s * f + c * l;
      min_x = std::min(min_x, x), max_x = std::max(max_x, x);
      min_y = std::min(min_y, y), max_y = std::max(max_y, y);
    }
  }
  WorldCostWindow w;
  w.resolution = target_resolution;
  w.min_ix = static_cast<int>(std::floor((min_x - target_origin_x) / target_resolution));
  w.min_iy = static_cast<int>(std::floor((min_y - target_origin_y) / target_resolution));
  w.max_ix = static_cast<int>(std::ceil((max_x - target_origin_x) / target_resolution));
  w.max_iy = static_cast<int>(std::ceil((max_y - target_origin_y) / target_resolution));
  w.size_x = w.max_ix - w.min_ix;
  w.size_y = w.max_iy - w.min_iy;
  w.origin_x = target_origin_x + w.min_ix * target_resolution;
  w.origin_y = target_origin_y + w.min_iy * target_resolution;
  w.data.assign(static_cast<std::size_t>(w.size_x) * w.size_y, costmap_values::kNoInformation);
  for (int iy = 0; iy < w.size_y; ++iy) {
    const double dy = w.origin_y + (iy + 0.5) * target_resolution - pose.y;
    for (int ix = 0; ix < w.size_x; ++ix) {
      const double dx = w.origin_x + (ix + 0.5) * target_resolution - pose.x;
      const int row = geometry.forwardToRow(c * dx + s * dy);
      const int col = geometry.leftToCol(-s * dx + c * dy);
      if (geometry.contains(row, col)) w.data[iy * w.size_x + ix] = values(row, col);
    }
  }
  return w;
}

}  // namespace terp_costmap_layer
