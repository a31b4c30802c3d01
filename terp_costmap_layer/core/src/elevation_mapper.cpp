#include "terp_costmap_layer/elevation_mapper.h"

#include <octomap/OcTreeNode.h>
#include <octomap/OccupancyOcTreeBase.h>
#include <pcl/filters/voxel_grid.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "terp_costmap_layer/terrain_features.h"

namespace terp_costmap_layer {

/// An occupancy voxel that remembers the highest point inserted into it [m].
class ElevationOcTreeNode : public octomap::OcTreeNode {
 public:
  float max_z = -std::numeric_limits<float>::infinity();

  void copyData(const ElevationOcTreeNode& from) {
    OcTreeNode::copyData(from);
    max_z = from.max_z;
  }
  bool operator==(const ElevationOcTreeNode& rhs) const {
    return OcTreeNode::operator==(rhs) && max_z == rhs.max_z;
  }
  /// Frees the (empty) child pointer array, as OctoMap's node destructor requires.
  void releaseChildArray() {
    delete[] children;
    children = nullptr;
  }
};

/// OctoMap occupancy tree of ElevationOcTreeNode. Always updated lazily (never pruned), so every
/// leaf is one voxel of `resolution` and keeps its own max_z.
class ElevationOcTree : public octomap::OccupancyOcTreeBase<ElevationOcTreeNode> {
 public:
  explicit ElevationOcTree(double resolution) : OccupancyOcTreeBase(resolution) {}
  ElevationOcTree* create() const override { return new ElevationOcTree(resolution); }
  std::string getTreeType() const override { return "terp::ElevationOcTree"; }

  /// Calls visit(x, y, z, size, node) for every occupied leaf whose box meets the axis-aligned
  /// box [x0 - r, x0 + r] x [y0 - r, y0 + r] x [z_lo, z_hi] [m]; (x, y, z) is the leaf's centre.
  /// A recursive walk that skips whole subtrees outside the box (faster than leaf_bbx_iterator).
  template <class Visit>
  void forEachOccupiedLeaf(double x0, double y0, double r, double z_lo, double z_hi,
                           const Visit& visit) const {
    if (root == nullptr || !nodeHasChildren(root)) return;  // a childless root is an empty tree
    const Box box{x0 - r, x0 + r, y0 - r, y0 + r, z_lo, z_hi};
    visitRecurs(root, 0.0, 0.0, 0.0, resolution * double(1u << tree_depth), box, visit);
  }

  /// Deletes every voxel whose horizontal box lies wholly farther than `radius` [m] from (x, y).
  /// Written here because OcTreeBaseImpl::deleteNode() frees inner nodes that still hold their
  /// child array, which trips OctoMap's own destructor assertion. When nothing is left the root
  /// goes too: OctoMap takes a childless root for a pruned node, and the next update would
  /// expand it into eight occupied leaves of half the map's size each.
  void deleteFartherThan(double x, double y, double radius) {
    if (root == nullptr) return;
    const double size = resolution * double(1u << tree_depth);
    if (forgetRecurs(root, 0.0, 0.0, size, x, y, radius)) clear();
  }

 private:
  struct Box {
    double x_lo, x_hi, y_lo, y_hi, z_lo, z_hi;
  };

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
  bool forgetRecurs(ElevationOcTreeNode* node, double cx, double cy, double size, double x,
                    double y, double radius) {
    if (!nodeHasChildren(node)) return false;
    const double q = size / 4.0;
    for (unsigned i = 0; i < 8; ++i) {
      if (!nodeChildExists(node, i)) continue;
      ElevationOcTreeNode* child = getNodeChild(node, i);
      const double ccx = cx + ((i & 1) ? q : -q), ccy = cy + ((i & 2) ? q : -q);
      const double dx = std::abs(ccx - x), dy = std::abs(ccy - y);
      if (std::hypot(dx + q, dy + q) <= radius) continue;  // wholly inside: keep all of it
      if (std::hypot(std::max(0.0, dx - q), std::max(0.0, dy - q)) > radius) {
        deleteSubtree(node, i);
      } else if (forgetRecurs(child, ccx, ccy, size / 2.0, x, y, radius)) {
        child->releaseChildArray();
        deleteNodeChild(node, i);
      }
    }
    return !nodeHasChildren(node);
  }

  void deleteSubtree(ElevationOcTreeNode* parent, unsigned index) {
    ElevationOcTreeNode* node = getNodeChild(parent, index);
    for (unsigned i = 0; i < 8; ++i) {
      if (nodeHasChildren(node) && nodeChildExists(node, i)) deleteSubtree(node, i);
    }
    node->releaseChildArray();
    deleteNodeChild(parent, index);
  }
};

namespace {

double nowMs() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double, std::milli>(clock::now().time_since_epoch()).count();
}

}  // namespace

void ElevationMapper::requireRepresentable(const RobotPose& pose) const {
  if (!pose.isFinite()) {
    throw std::invalid_argument("ElevationMapper: the robot pose is not finite");
  }
  // OctoMap keys are 16 bits per axis: coordinates within +-32768 voxels of the origin. The
  // whole grid around the robot, and its height band, must fit.
  const double range = params_.octree_resolution * 32768.0;
  const double reach = geometry().halfDiagonal();
  const double band = std::max(-params_.min_relative_z, params_.max_relative_z);
  if (std::abs(pose.x) + reach >= range || std::abs(pose.y) + reach >= range ||
      std::abs(pose.z) + band >= range) {
    std::ostringstream s;
    s << "ElevationMapper: the robot pose (" << pose.x << ", " << pose.y << ", " << pose.z
      << ") m lies beyond what the OctoMap represents at octree_resolution "
      << params_.octree_resolution << " m (+-" << range << " m, less the grid's reach of " << reach
      << " m); re-centre the map frame";
    throw std::invalid_argument(s.str());
  }
}

ElevationMapper::ElevationMapper(const ElevationMapParams& params) : params_(params) {
  params_.validate();
  tree_ = std::make_unique<ElevationOcTree>(params_.octree_resolution);
}

ElevationMapper::~ElevationMapper() = default;

InsertStats ElevationMapper::insertCloud(const Eigen::Ref<const PointMatrix>& points_world,
                                         const RobotPose& pose,
                                         const std::optional<Eigen::Vector3d>& sensor_origin) {
  requireRepresentable(pose);
  if (sensor_origin && !sensor_origin->allFinite()) {
    throw std::invalid_argument("ElevationMapper: the sensor origin is not finite");
  }
  const double start = nowMs();
  InsertStats stats;
  stats.input_points = static_cast<std::size_t>(points_world.rows());
  const double ground = pose.z - params_.robot_frame_height;
  const double self_r2 = params_.self_filter_radius * params_.self_filter_radius;

  auto kept = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  kept->reserve(stats.input_points);
  for (Eigen::Index i = 0; i < points_world.rows(); ++i) {
    const float x = points_world(i, 0), y = points_world(i, 1), z = points_world(i, 2);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      ++stats.non_finite;
      continue;
    }
    const double rel_z = z - ground;
    if (rel_z < params_.min_relative_z || rel_z > params_.max_relative_z) {
      ++stats.out_of_limits;
      continue;
    }
    const double dx = x - pose.x, dy = y - pose.y;
    if (dx * dx + dy * dy < self_r2) {
      ++stats.self_filtered;
      continue;
    }
    kept->push_back(pcl::PointXYZ(x, y, z));
  }
  return insertFiltered(std::move(kept), stats, pose, start, sensor_origin);
}

InsertStats ElevationMapper::insertCloud(const pcl::PointCloud<pcl::PointXYZ>& cloud_world,
                                         const RobotPose& pose,
                                         const std::optional<Eigen::Vector3d>& sensor_origin) {
  // One filtering path: view the PCL points (x, y, z, padding) as an N x 3 strided matrix.
  using Stride = Eigen::Stride<Eigen::Dynamic, 1>;
  const Eigen::Index stride = sizeof(pcl::PointXYZ) / sizeof(float);
  Eigen::Map<const PointMatrix, 0, Stride> view(
      cloud_world.empty() ? nullptr : &cloud_world.points[0].x,
      static_cast<Eigen::Index>(cloud_world.size()), 3, Stride(stride, 1));
  return insertCloud(view, pose, sensor_origin);
}

InsertStats ElevationMapper::insertFiltered(pcl::PointCloud<pcl::PointXYZ>::Ptr kept,
                                            InsertStats stats, const RobotPose& pose,
                                            double filter_start_ms,
                                            const std::optional<Eigen::Vector3d>& sensor_origin) {
  pcl::PointCloud<pcl::PointXYZ> filtered;
  if (!kept->empty()) {
    pcl::VoxelGrid<pcl::PointXYZ> voxel;
    const float leaf = static_cast<float>(params_.voxel_leaf_size);
    voxel.setLeafSize(leaf, leaf, leaf);
    voxel.setInputCloud(kept);
    voxel.filter(filtered);
  }
  stats.after_voxel_filter = filtered.size();
  const double insert_start = nowMs();
  stats.filter_ms = insert_start - filter_start_ms;

  // One occupancy update per voxel and scan (as OctoMap's own insertPointCloud does), carrying
  // the highest point that fell into the voxel.
  std::unordered_map<octomap::OcTreeKey, float, octomap::OcTreeKey::KeyHash> voxels;
  voxels.reserve(filtered.size());
  for (const auto& p : filtered.points) {
    octomap::OcTreeKey key;
    if (!tree_->coordToKeyChecked(p.x, p.y, p.z, key)) continue;
    const auto [it, inserted] = voxels.try_emplace(key, p.z);
    if (!inserted) it->second = std::max(it->second, p.z);
  }
  const float hit = tree_->getProbHitLog();
  for (const auto& [key, z] : voxels) {
    ElevationOcTreeNode* node = tree_->updateNode(key, true, true);
    // At most one hit above where it started: the voxel was new or free, its old top is void.
    node->max_z = node->getLogOdds() <= hit ? z : std::max(node->max_z, z);
  }
  stats.voxels_updated = voxels.size();
  const double clear_start = nowMs();
  if (sensor_origin && params_.clearing_rays > 0) {
    clearAlongRays(filtered, voxels, pose, *sensor_origin, stats);
  }
  stats.clear_ms = nowMs() - clear_start;
  forgetFarRegions(pose);
  stats.insert_ms = nowMs() - insert_start - stats.clear_ms;
  return stats;
}

void ElevationMapper::clearAlongRays(
    const pcl::PointCloud<pcl::PointXYZ>& endpoints,
    const std::unordered_map<octomap::OcTreeKey, float, octomap::OcTreeKey::KeyHash>& hit,
    const RobotPose& pose, const Eigen::Vector3d& origin, InsertStats& stats) {
  // The lowest height at which a ray of this cloud crossed each OctoMap column (res x res [m])
  // of the square the grid reaches into, each ray counting with its highest point inside the
  // column (so a voxel's top above it is above the ray wherever in the column it lies).
  const double res = tree_->getResolution();
  const double reach = geometry().halfDiagonal();
  const int side = static_cast<int>(std::ceil(2.0 * reach / res)) + 1;
  const double x0 = pose.x - reach, y0 = pose.y - reach;
  std::vector<float> floor(static_cast<std::size_t>(side) * side,
                           std::numeric_limits<float>::infinity());
  const auto column = [&](double x, double y) -> int {
    const int ix = static_cast<int>(std::floor((x - x0) / res));
    const int iy = static_cast<int>(std::floor((y - y0) / res));
    return (ix < 0 || iy < 0 || ix >= side || iy >= side) ? -1 : iy * side + ix;
  };
  std::vector<std::size_t> inside;  // endpoints inside the grid's reach, thinned evenly below
  inside.reserve(endpoints.size());
  for (std::size_t i = 0; i < endpoints.size(); ++i) {
    if (column(endpoints[i].x, endpoints[i].y) >= 0) inside.push_back(i);
  }
  const std::size_t rays = std::min(inside.size(), static_cast<std::size_t>(params_.clearing_rays));
  for (std::size_t r = 0; r < rays; ++r) {
    const auto& p = endpoints[inside[r * inside.size() / rays]];
    const double dx = p.x - origin.x(), dy = p.y - origin.y(), dz = p.z - origin.z();
    const double length = std::hypot(dx, dy);
    if (length < res) continue;  // straight down: no column crossed
    ++stats.clearing_rays;
    // The columns the ray crosses, in order (a 2-D DDA), each with the ray's highest point in it.
    const double gx = (origin.x() - x0) / res, gy = (origin.y() - y0) / res;
    int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
    const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
    const double ux = dx / res, uy = dy / res;  // columns per unit of t
    const double inf = std::numeric_limits<double>::infinity();
    double tx = ux != 0 ? ((sx > 0 ? ix + 1 - gx : gx - ix) / std::abs(ux)) : inf;
    double ty = uy != 0 ? ((sy > 0 ? iy + 1 - gy : gy - iy) / std::abs(uy)) : inf;
    const double dtx = ux != 0 ? 1.0 / std::abs(ux) : inf, dty = uy != 0 ? 1.0 / std::abs(uy) : inf;
    double t_in = 0;
    while (t_in < 1.0) {
      const double t_out = std::min({tx, ty, 1.0});
      if (ix >= 0 && iy >= 0 && ix < side && iy < side) {
        float& f = floor[static_cast<std::size_t>(iy) * side + ix];
        const double highest = origin.z() + dz * (dz > 0 ? t_out : t_in);
        f = std::min(f, static_cast<float>(highest));
      }
      t_in = t_out;
      if (tx < ty) {
        ix += sx;
        tx += dtx;
      } else {
        iy += sy;
        ty += dty;
      }
    }
  }
  // Every occupied voxel whose top lies more than clearing_tolerance above a ray that crossed
  // its column is contradicted: on terrain, a thing reaching that high would have stopped it.
  std::vector<octomap::OcTreeKey> missed;
  std::vector<std::pair<octomap::OcTreeKey, float>> lowered;
  const double tol = params_.clearing_tolerance;
  const double ground = pose.z - params_.robot_frame_height;
  tree_->forEachOccupiedLeaf(
      pose.x, pose.y, reach, ground + params_.min_relative_z, ground + params_.max_relative_z,
      [&](double x, double y, double z, double, const ElevationOcTreeNode& node) {
        const int c = column(x, y);
        if (c < 0 || !(node.max_z > floor[c] + tol)) return;
        const octomap::OcTreeKey key = tree_->coordToKey(x, y, z);
        const auto h = hit.find(key);
        if (h == hit.end()) {
          missed.push_back(key);
        } else if (h->second <= floor[c] + tol) {  // hit lower down this time: the new top
          lowered.emplace_back(key, h->second);
        }
      });
  for (const octomap::OcTreeKey& key : missed) tree_->updateNode(key, false, true);
  for (const auto& [key, top] : lowered) tree_->search(key)->max_z = top;
  stats.voxels_cleared = missed.size() + lowered.size();
}

void ElevationMapper::forgetFarRegions(const RobotPose& pose) {
  tree_->deleteFartherThan(pose.x, pose.y, params_.keep_radius);
}

ElevationMap ElevationMapper::extract(const RobotPose& pose) const {
  requireRepresentable(pose);
  const double start = nowMs();
  ElevationMap map;
  map.geometry = geometry();
  map.pose = pose;
  const double res = tree_->getResolution();
  map.reference_z = pose.z - params_.robot_frame_height;
  const int n = map.geometry.size;

  constexpr float kNone = -std::numeric_limits<float>::infinity();
  Grid top = Grid::Constant(n, n, kNone);
  const double cos_yaw = std::cos(pose.yaw), sin_yaw = std::sin(pose.yaw);
  const auto deposit = [&](double x, double y, float z) {
    const double dx = x - pose.x, dy = y - pose.y;
    const int row = map.geometry.forwardToRow(cos_yaw * dx + sin_yaw * dy);
    const int col = map.geometry.leftToCol(-sin_yaw * dx + cos_yaw * dy);
    if (map.geometry.contains(row, col) && z > top(row, col)) top(row, col) = z;
  };
  const double reach = map.geometry.halfDiagonal();
  tree_->forEachOccupiedLeaf(
      pose.x, pose.y, reach, map.reference_z + params_.min_relative_z,
      map.reference_z + params_.max_relative_z,
      [&](double x, double y, double, double size, const ElevationOcTreeNode& node) {
        ++map.leaves_visited;
        const float z = static_cast<float>(node.max_z - map.reference_z);
        if (size < 1.5 * res) {
          deposit(x, y, z);
          return;
        }
        // A leaf larger than a voxel (a pruned tree; this mapper never
        // prunes): deposit its voxel columns, only those within the grid's
        // reach, so the work stays bounded by the grid.
        ++map.merged_leaves;
        const double x_lo = std::max(x - size / 2.0, pose.x - reach);
        const double x_hi = std::min(x + size / 2.0, pose.x + reach);
        const double y_lo = std::max(y - size / 2.0, pose.y - reach);
        const double y_hi = std::min(y + size / 2.0, pose.y + reach);
        for (double cx = x_lo + res / 2.0; cx < x_hi; cx += res) {
          for (double cy = y_lo + res / 2.0; cy < y_hi; cy += res) deposit(cx, cy, z);
        }
      });
  map.observed = top.array() > kNone;
  map.elevation = map.observed.select(top, Grid::Zero(n, n));
  const double fill_start = nowMs();
  map.extract_ms = fill_start - start;
  nearestNeighbourFill(map.elevation, map.observed);
  map.fill_ms = nowMs() - fill_start;
  return map;
}

void ElevationMapper::clear() {
  tree_->clear();
}

std::size_t ElevationMapper::numLeaves() const {
  return tree_->getNumLeafNodes();
}

}  // namespace terp_costmap_layer
