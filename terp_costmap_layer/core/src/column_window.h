// A square window of OctoMap columns that follows the robot, each holding a summary of its
// occupied voxels, so that reading E and clearing read columns instead of walking the tree.
// Private to the core (ElevationMapper keeps it equal to its tree; the gtests compare the two).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>

namespace terp_costmap_layer {

/// The occupied voxels of one OctoMap column (res x res, all heights): their highest and lowest
/// point and the range of their z keys. Empty when kz_lo > kz_hi.
struct ColumnSummary {
  float top = -std::numeric_limits<float>::infinity();
  float bottom = std::numeric_limits<float>::infinity();
  std::uint16_t kz_lo = 0xFFFF;
  std::uint16_t kz_hi = 0;

  bool empty() const { return kz_lo > kz_hi; }
  void add(std::uint16_t kz, float max_z, float min_z) {
    if (max_z > top) top = max_z;
    if (min_z < bottom) bottom = min_z;
    if (kz < kz_lo) kz_lo = kz;
    if (kz > kz_hi) kz_hi = kz;
  }
};

/// side x side columns, keys [x0, x0 + side) x [y0, y0 + side), stored circularly so that moving
/// the window by d columns re-reads only the d rows or columns of slots that now hold other keys.
/// Columns are addressed by their OctoMap keys (ints here: a window near the edge of the
/// OctoMap's range may reach keys it cannot hold; those stay empty).
class ColumnWindow {
 public:
  /// A key rectangle [kx_lo, kx_hi] x [ky_lo, ky_hi] (inclusive) whose slots were emptied.
  struct Rect {
    int kx_lo, kx_hi, ky_lo, ky_hi;
  };

  explicit ColumnWindow(int side)
      : side_(side), slots_(static_cast<std::size_t>(side) * side), dirty_flag_(slots_.size(), 0) {}

  int side() const { return side_; }
  bool placed() const { return placed_; }
  int x0() const { return x0_; }
  int y0() const { return y0_; }
  bool contains(int kx, int ky) const {
    return placed_ && kx >= x0_ && kx < x0_ + side_ && ky >= y0_ && ky < y0_ + side_;
  }
  ColumnSummary& at(int kx, int ky) { return slots_[slot(kx, ky)]; }
  const ColumnSummary& at(int kx, int ky) const { return slots_[slot(kx, ky)]; }

  /// Forgets every column and the placement.
  void clear() {
    placed_ = false;
    for (ColumnSummary& c : slots_) c = ColumnSummary{};
    for (std::size_t s : dirty_) dirty_flag_[s] = 0;
    dirty_.clear();
  }

  /// Centres the window on column (kx, ky): empties the slots of the keys that enter and calls
  /// refill(rect) for each rectangle of them (all of the window when it moves by side or more).
  template <class Refill>
  void centreOn(int kx, int ky, const Refill& refill) {
    const int nx = kx - side_ / 2, ny = ky - side_ / 2;
    if (placed_ && nx == x0_ && ny == y0_) return;
    if (!placed_ || std::abs(nx - x0_) >= side_ || std::abs(ny - y0_) >= side_) {
      clear();  // every slot refilled below, dirty or not
      placed_ = true;
      x0_ = nx;
      y0_ = ny;
      refill(Rect{nx, nx + side_ - 1, ny, ny + side_ - 1});
      return;
    }
    // Entering columns: a band of x (over the new y range), then a band of y over the x keys
    // both windows share.
    const int ox = x0_, oy = y0_;
    x0_ = nx;
    y0_ = ny;
    const auto empty_and_refill = [&](Rect r) {
      if (r.kx_lo > r.kx_hi || r.ky_lo > r.ky_hi) return;
      for (int y = r.ky_lo; y <= r.ky_hi; ++y) {
        for (int x = r.kx_lo; x <= r.kx_hi; ++x) {
          at(x, y) = ColumnSummary{};
          dirty_flag_[slot(x, y)] = 0;  // refilled now: no need to re-read it again
        }
      }
      refill(r);
    };
    if (nx > ox) empty_and_refill(Rect{ox + side_, nx + side_ - 1, ny, ny + side_ - 1});
    if (nx < ox) empty_and_refill(Rect{nx, ox - 1, ny, ny + side_ - 1});
    const int sx_lo = std::max(nx, ox), sx_hi = std::min(nx, ox) + side_ - 1;
    if (ny > oy) empty_and_refill(Rect{sx_lo, sx_hi, oy + side_, ny + side_ - 1});
    if (ny < oy) empty_and_refill(Rect{sx_lo, sx_hi, ny, oy - 1});
  }

  /// Calls f(kx, summary) for the columns kx_lo..kx_hi of row ky (all inside the window).
  template <class F>
  void forEachInRow(int ky, int kx_lo, int kx_hi, const F& f) const {
    const ColumnSummary* row = &slots_[static_cast<std::size_t>(mod(ky, side_)) * side_];
    int m = mod(kx_lo, side_);
    for (int kx = kx_lo; kx <= kx_hi; ++kx) {
      f(kx, row[m]);
      if (++m == side_) m = 0;
    }
  }

  /// Marks column (kx, ky) for re-reading (a voxel in it was freed, lowered or deleted).
  void markDirty(int kx, int ky) {
    if (!contains(kx, ky)) return;
    const std::size_t s = slot(kx, ky);
    if (dirty_flag_[s]) return;
    dirty_flag_[s] = 1;
    dirty_.push_back(s);
  }

  /// Calls reread(kx, ky) for each column marked dirty since the last call and not refilled
  /// since (after emptying it).
  template <class Reread>
  void rereadDirty(const Reread& reread) {
    for (std::size_t s : dirty_) {
      if (!dirty_flag_[s]) continue;
      dirty_flag_[s] = 0;
      slots_[s] = ColumnSummary{};
      reread(keyOfSlotX(s), keyOfSlotY(s));
    }
    dirty_.clear();
  }

 private:
  static int mod(int v, int m) {
    const int r = v % m;
    return r < 0 ? r + m : r;
  }
  std::size_t slot(int kx, int ky) const {
    return static_cast<std::size_t>(mod(ky, side_)) * side_ + mod(kx, side_);
  }
  // The key a slot holds in the current placement.
  int keyOfSlotX(std::size_t s) const {
    const int m = static_cast<int>(s % side_);
    return x0_ + mod(m - x0_, side_);
  }
  int keyOfSlotY(std::size_t s) const {
    const int m = static_cast<int>(s / side_);
    return y0_ + mod(m - y0_, side_);
  }

  int side_;
  bool placed_ = false;
  int x0_ = 0, y0_ = 0;
  std::vector<ColumnSummary> slots_;
  std::vector<std::uint8_t> dirty_flag_;
  std::vector<std::size_t> dirty_;
};

}  // namespace terp_costmap_layer
