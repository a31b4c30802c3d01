// Voxel-grid downsampling (the centroid of the points in each cubic leaf) in linear time, and the
// radix sort it and the mapper's batched OctoMap update share.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace terp_costmap_layer {

/// Sorts `items` by their `key` member (unsigned, its low `bits` bits significant), stably, by
/// least-significant-digit radix sort; `scratch` is a buffer of the same type kept by the caller.
template <class Item>
void radixSortByKey(std::vector<Item>& items, std::vector<Item>& scratch, int bits) {
  if (bits <= 0 || items.size() < 2) return;
  // As few passes of at most 13 bits as the key needs (a 32 KiB histogram stays in cache).
  const int passes = (bits + 12) / 13, digit = (bits + passes - 1) / passes;
  const std::uint64_t mask = (std::uint64_t{1} << digit) - 1;
  std::vector<std::uint32_t> count((std::size_t{1} << digit) + 1);
  scratch.resize(items.size());
  for (int shift = 0; shift < bits; shift += digit) {
    std::fill(count.begin(), count.end(), 0u);
    for (const Item& e : items) ++count[((e.key >> shift) & mask) + 1];
    for (std::size_t b = 1; b < count.size(); ++b) count[b] += count[b - 1];
    for (const Item& e : items) scratch[count[(e.key >> shift) & mask]++] = e;
    items.swap(scratch);
  }
}

/// pcl::VoxelGrid<pcl::PointXYZ> without its comparison sort: the centroid of the points that
/// fall into each cubic leaf of edge `leaf`. Leaves are indexed as PCL indexes them
/// (floor(coordinate x (1 / leaf)), in single precision), so both find the same leaves; the
/// centroids agree to float rounding (PCL sums a leaf's points in its sort's order, this filter
/// sums runs of consecutive points first); the output is ordered by leaf (x, then y, then z), PCL's
/// by (z, y, x). Unlike PCL, which returns a cloud whose bounding box holds more than 2^31 leaves
/// unfiltered (with a warning), this filter downsamples any finite cloud. Its buffers are kept, so
/// a filter reused for every cloud allocates nothing once they have grown.
class VoxelCentroidFilter {
 public:
  /// Throws std::invalid_argument unless `leaf` [m] is positive and finite.
  explicit VoxelCentroidFilter(float leaf);

  /// The centroids of `points` (finite, metres). The reference stays
  /// valid until the next call.
  const std::vector<Eigen::Vector3f>& filter(const std::vector<Eigen::Vector3f>& points);

  float leaf() const { return leaf_; }

 private:
  struct Run {  // consecutive input points in one leaf: its packed index, their sum and count
    std::uint64_t key;
    Eigen::Vector3f sum;
    std::uint32_t count;
  };

  void filterFarApart(const std::vector<Eigen::Vector3f>& points);

  float leaf_;
  float inverse_;
  std::vector<std::array<std::int32_t, 3>> cells_;  // leaf index per point
  std::vector<Run> runs_, scratch_;
  std::vector<Eigen::Vector3f> centroids_;
};

}  // namespace terp_costmap_layer
