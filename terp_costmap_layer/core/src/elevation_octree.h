// The mapper's OctoMap: an occupancy tree whose voxels also keep their highest and lowest point,
// with the batched update, the boxed leaf walk and the forgetting the mapper needs. Private to the
// core.
#pragma once

#include <octomap/OcTreeNode.h>
#include <octomap/OccupancyOcTreeBase.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace terp_costmap_layer {

/// An occupancy voxel that remembers the highest and the lowest point inserted into it [m].
class ElevationOcTreeNode : public octomap::OcTreeNode {
 public:
  float max_z = -std::numeric_limits<float>::infinity();
  float min_z = std::numeric_limits<float>::infinity();

  void copyData(const ElevationOcTreeNode& from) {
    OcTreeNode::copyData(from);
    max_z = from.max_z;
    min_z = from.min_z;
  }
  bool operator==(const ElevationOcTreeNode& rhs) const {
    return OcTreeNode::operator==(rhs) && max_z == rhs.max_z && min_z == rhs.min_z;
  }
  /// Frees the (empty) child pointer array, as OctoMap's node destructor requires.
  void releaseChildArray() {
    delete[] children;
    children = nullptr;
  }
};

/// One occupancy hit of a cloud: the voxel and the highest and lowest point that fell into it [m].
struct VoxelHit {
  octomap::OcTreeKey key;
  float z;
  float z_min;
};

/// A hit with a sort key (the mapper's packed x, y, z key).
struct KeyedVoxelHit {
  std::uint64_t key;
  VoxelHit hit;
};

/// OctoMap occupancy tree of ElevationOcTreeNode. Always updated lazily (never pruned), so every
/// leaf is one voxel of `resolution` and keeps its own max_z and min_z.
class ElevationOcTree : public octomap::OccupancyOcTreeBase<ElevationOcTreeNode> {
 public:
  explicit ElevationOcTree(double resolution) : OccupancyOcTreeBase(resolution) {}
  ElevationOcTree* create() const override { return new ElevationOcTree(resolution); }
  std::string getTreeType() const override { return "terp::ElevationOcTree"; }

  /// One lazy occupancy hit per voxel of `hits`, which must be sorted by key (x, then y, then z)
  /// and unique: the same tree as updateNode(key, true, true) per hit, but each descent starts
  /// where the previous key's path branches off instead of at the root. A voxel that was free
  /// (or new) before its hit takes the hit's z and z_min as its highest and lowest point, any
  /// other the higher and the lower of the two. Calls on_leaf(key, was_occupied, old_max_z,
  /// old_min_z, node) after each update.
  template <class OnLeaf>
  void hitSorted(const std::vector<VoxelHit>& hits, const OnLeaf& on_leaf) {
    if (hits.empty()) return;
    bool created[17] = {false};
    if (root == nullptr) {
      root = new ElevationOcTreeNode();
      ++tree_size;
      created[0] = true;
    }
    ElevationOcTreeNode* path[17] = {root};
    const float hit = prob_hit_log;
    const octomap::OcTreeKey* previous = nullptr;
    for (const VoxelHit& h : hits) {
      // The depth down to which this key's path is the previous key's.
      unsigned depth = 0;
      if (previous != nullptr) {
        const unsigned differ =
            (h.key[0] ^ (*previous)[0]) | (h.key[1] ^ (*previous)[1]) | (h.key[2] ^ (*previous)[2]);
        depth = differ == 0 ? tree_depth : tree_depth - 1 - highestBit(differ);
        for (unsigned d = 1; d <= depth; ++d) created[d] = false;  // made by an earlier hit
      }
      for (; depth < tree_depth; ++depth) {
        ElevationOcTreeNode* node = path[depth];
        const unsigned pos = octomap::computeChildIdx(h.key, tree_depth - 1 - depth);
        created[depth + 1] = false;
        if (!nodeChildExists(node, pos)) {
          if (!nodeHasChildren(node) && !created[depth]) {
            expandNode(node);  // a pruned node, as OctoMap's own update treats it
          } else {
            createNodeChild(node, pos);
            created[depth + 1] = true;
          }
        }
        path[depth + 1] = getNodeChild(node, pos);
      }
      ElevationOcTreeNode* leaf = path[tree_depth];
      const bool was_occupied = isNodeOccupied(leaf);
      const float old_max_z = leaf->max_z, old_min_z = leaf->min_z;
      if (leaf->getLogOdds() < clamping_thres_max) updateNodeLogOdds(leaf, hit);
      const bool afresh = leaf->getLogOdds() <= hit;
      leaf->max_z = afresh ? h.z : std::max(leaf->max_z, h.z);
      leaf->min_z = afresh ? h.z_min : std::min(leaf->min_z, h.z_min);
      on_leaf(h.key, was_occupied, old_max_z, old_min_z, *leaf);
      previous = &h.key;
    }
  }

  /// Calls visit(x, y, z, size, node) for every occupied leaf whose box meets the axis-aligned
  /// box [x_lo, x_hi] x [y_lo, y_hi] x [z_lo, z_hi] [m]; (x, y, z) is the leaf's centre.
  /// A recursive walk that skips whole subtrees outside the box (faster than leaf_bbx_iterator).
  template <class Visit>
  void forEachOccupiedLeaf(double x_lo, double x_hi, double y_lo, double y_hi, double z_lo,
                           double z_hi, const Visit& visit) const {
    if (root == nullptr || !nodeHasChildren(root)) return;  // a childless root is an empty tree
    const Box box{x_lo, x_hi, y_lo, y_hi, z_lo, z_hi};
    visitRecurs(root, 0.0, 0.0, 0.0, resolution * double(1u << tree_depth), box, visit);
  }

  /// Deletes every voxel whose horizontal box lies wholly farther than `radius` [m] from (x, y),
  /// calling on_delete(x, y) with the centre of each deleted leaf.
  /// Written here because OcTreeBaseImpl::deleteNode() frees inner nodes that still hold their
  /// child array, which trips OctoMap's own destructor assertion. When nothing is left the root
  /// goes too: OctoMap takes a childless root for a pruned node, and the next update would
  /// expand it into eight occupied leaves of half the map's size each.
  template <class OnDelete>
  void deleteFartherThan(double x, double y, double radius, const OnDelete& on_delete) {
    if (root == nullptr) return;
    const double size = resolution * double(1u << tree_depth);
    if (forgetRecurs(root, 0.0, 0.0, size, x, y, radius, on_delete)) clear();
  }

  /// Deletes the voxel of `key` if the tree holds it as a leaf of full depth, and every inner
  /// node left without children on the way up (the root too, as in deleteFartherThan()).
  /// Returns whether it was there.
  bool deleteVoxel(const octomap::OcTreeKey& key) {
    if (root == nullptr) return false;
    ElevationOcTreeNode* path[32];
    unsigned child_of[32];
    ElevationOcTreeNode* node = root;
    const int depth = static_cast<int>(tree_depth);
    for (int d = 0; d < depth; ++d) {
      const unsigned i = octomap::computeChildIdx(key, depth - 1 - d);
      if (!nodeHasChildren(node) || !nodeChildExists(node, i)) return false;
      path[d] = node;
      child_of[d] = i;
      node = getNodeChild(node, i);
    }
    if (nodeHasChildren(node)) return false;
    for (int d = depth - 1; d >= 0; --d) {
      getNodeChild(path[d], child_of[d])->releaseChildArray();
      deleteNodeChild(path[d], child_of[d]);
      if (nodeHasChildren(path[d])) break;
    }
    if (!nodeHasChildren(root)) clear();
    return true;
  }

 private:
  struct Box {
    double x_lo, x_hi, y_lo, y_hi, z_lo, z_hi;
  };

  static unsigned highestBit(unsigned v) { return 31u - static_cast<unsigned>(__builtin_clz(v)); }

  template <class Visit>
  void visitRecurs(const ElevationOcTreeNode* node, double cx, double cy, double cz, double size,
                   const Box& box, const Visit& visit) const {
    const double h = size / 2.0;
    if (cx + h < box.x_lo || cx - h > box.x_hi || cy + h < box.y_lo || cy - h > box.y_hi ||
        cz + h < box.z_lo || cz - h > box.z_hi) {
      return;
    }
    if (!nodeHasChildren(node)) {
      if (isNodeOccupied(node)) visit(cx, cy, cz, size, *node);
      return;
    }
    const double q = size / 4.0;
    for (unsigned i = 0; i < 8; ++i) {
      if (!nodeChildExists(node, i)) continue;
      visitRecurs(getNodeChild(node, i), cx + ((i & 1) ? q : -q), cy + ((i & 2) ? q : -q),
                  cz + ((i & 4) ? q : -q), h, box, visit);
    }
  }

  // Returns true if `node` (centre (cx, cy), edge `size`) has lost all its children.
  template <class OnDelete>
  bool forgetRecurs(ElevationOcTreeNode* node, double cx, double cy, double size, double x,
                    double y, double radius, const OnDelete& on_delete) {
    if (!nodeHasChildren(node)) return false;
    const double q = size / 4.0;
    for (unsigned i = 0; i < 8; ++i) {
      if (!nodeChildExists(node, i)) continue;
      ElevationOcTreeNode* child = getNodeChild(node, i);
      const double ccx = cx + ((i & 1) ? q : -q), ccy = cy + ((i & 2) ? q : -q);
      const double dx = std::abs(ccx - x), dy = std::abs(ccy - y);
      if (std::hypot(dx + q, dy + q) <= radius) continue;  // wholly inside: keep all of it
      if (std::hypot(std::max(0.0, dx - q), std::max(0.0, dy - q)) > radius) {
        deleteSubtree(node, i, ccx, ccy, size / 2.0, on_delete);
      } else if (forgetRecurs(child, ccx, ccy, size / 2.0, x, y, radius, on_delete)) {
        child->releaseChildArray();
        deleteNodeChild(node, i);
      }
    }
    return !nodeHasChildren(node);
  }

  template <class OnDelete>
  void deleteSubtree(ElevationOcTreeNode* parent, unsigned index, double cx, double cy, double size,
                     const OnDelete& on_delete) {
    ElevationOcTreeNode* node = getNodeChild(parent, index);
    if (!nodeHasChildren(node)) {
      on_delete(cx, cy);
    } else {
      const double q = size / 4.0;
      for (unsigned i = 0; i < 8; ++i) {
        if (!nodeChildExists(node, i)) continue;
        deleteSubtree(node, i, cx + ((i & 1) ? q : -q), cy + ((i & 2) ? q : -q), size / 2.0,
                      on_delete);
      }
    }
    node->releaseChildArray();
    deleteNodeChild(parent, index);
  }
};

}  // namespace terp_costmap_layer
