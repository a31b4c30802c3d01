#include "terp_costmap_layer/voxel_filter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace terp_costmap_layer {

namespace {

int bitWidth(std::uint64_t v) {
  return v == 0 ? 0 : 64 - __builtin_clzll(v);
}

}  // namespace

VoxelCentroidFilter::VoxelCentroidFilter(float leaf) : leaf_(leaf) {
  if (!(leaf > 0) || !std::isfinite(leaf)) {
    throw std::invalid_argument("VoxelCentroidFilter: the leaf size must be positive and finite");
  }
  inverse_ = 1.0f / leaf;  // as pcl::VoxelGrid::setLeafSize
}

const std::vector<Eigen::Vector3f>& VoxelCentroidFilter::filter(
    const std::vector<Eigen::Vector3f>& points) {
  centroids_.clear();
  runs_.clear();
  if (points.empty()) return centroids_;
  // Leaf indices exactly as PCL computes them: floor of a single-precision product (in 32 bits;
  // a cloud beyond 2^30 leaves from the origin takes the ordered map below).
  constexpr float kLimit = 1073741824.0f;  // 2^30
  cells_.resize(points.size());
  std::int32_t lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::numeric_limits<std::int32_t>::max();
    hi[a] = std::numeric_limits<std::int32_t>::min();
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const float v = std::floor(points[i][a] * inverse_);
      if (!(std::abs(v) < kLimit)) {
        filterFarApart(points);
        return centroids_;
      }
      const auto c = static_cast<std::int32_t>(v);
      cells_[i][a] = c;
      lo[a] = std::min(lo[a], c);
      hi[a] = std::max(hi[a], c);
    }
  }
  int bits[3];
  for (int a = 0; a < 3; ++a) bits[a] = bitWidth(static_cast<std::uint64_t>(hi[a] - lo[a]));
  // Runs of consecutive points in one leaf (a LiDAR's neighbouring returns mostly are), keyed by
  // the leaf's index relative to the lowest, packed (x, y, z): at most 3 x 31 bits... of which a
  // cloud within 2^21 leaves per axis (210 km at 0.1 m) needs no more than 64.
  if (bits[0] + bits[1] + bits[2] > 64) {
    filterFarApart(points);
    return centroids_;
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto rel = [&](int a) { return static_cast<std::uint64_t>(cells_[i][a] - lo[a]); };
    const std::uint64_t key = (rel(0) << (bits[1] + bits[2])) | (rel(1) << bits[2]) | rel(2);
    if (!runs_.empty() && runs_.back().key == key) {
      runs_.back().sum += points[i];
      ++runs_.back().count;
    } else {
      runs_.push_back(Run{key, points[i], 1});
    }
  }
  // Stably by leaf, so that a leaf's runs stay in input order; then one centroid per leaf.
  radixSortByKey(runs_, scratch_, bits[0] + bits[1] + bits[2]);
  for (std::size_t first = 0; first < runs_.size();) {
    Eigen::Vector3f sum = runs_[first].sum;
    std::size_t count = runs_[first].count, last = first + 1;
    for (; last < runs_.size() && runs_[last].key == runs_[first].key; ++last) {
      sum += runs_[last].sum;
      count += runs_[last].count;
    }
    centroids_.push_back(sum / static_cast<float>(count));
    first = last;
  }
  return centroids_;
}

void VoxelCentroidFilter::filterFarApart(const std::vector<Eigen::Vector3f>& points) {
  // Leaves too far apart (or too far out) to pack: an ordered map of them (only a cloud scattered
  // over hundreds of kilometres comes here).
  std::map<std::array<double, 3>, std::pair<Eigen::Vector3f, std::size_t>> leaves;
  for (const Eigen::Vector3f& p : points) {
    const std::array<double, 3> c = {std::floor(p.x() * inverse_), std::floor(p.y() * inverse_),
                                     std::floor(p.z() * inverse_)};
    const auto [it, inserted] = leaves.try_emplace(c, p, 1);
    if (!inserted) {
      it->second.first += p;
      ++it->second.second;
    }
  }
  for (const auto& [c, sum_count] : leaves) {
    centroids_.push_back(sum_count.first / static_cast<float>(sum_count.second));
  }
}

}  // namespace terp_costmap_layer
