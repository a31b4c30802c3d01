#include "terp_costmap_layer/elevation_mapper.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "column_window.h"
#include "elevation_octree.h"
#include "terp_costmap_layer/terrain_features.h"

namespace terp_costmap_layer {

namespace {

double nowMs() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double, std::milli>(clock::now().time_since_epoch()).count();
}

constexpr float kNone = -std::numeric_limits<float>::infinity();  // no point in the cell

// E and the observed mask from the highest point per cell (kNone where there is none), the
// column spans, then the nearest-neighbour fill from the observed cells that hold no moving
// obstacle (map.moving, set before); the timings from `start_ms`.
void finishMap(ElevationMap& map, const Grid& top, Grid span, double start_ms) {
  const int n = map.geometry.size;
  map.observed = top.array() > kNone;
  map.column_span = std::move(span);
  map.elevation = map.observed.select(top, Grid::Zero(n, n));
  const double fill_start = nowMs();
  map.extract_ms = fill_start - start_ms;
  if (map.moving.any()) {
    const MaskGrid sources = map.observed.array() && !map.moving.array();
    const Grid measured = map.elevation;
    nearestNeighbourFill(map.elevation, sources);
    map.elevation = map.observed.select(measured, map.elevation);
  } else {
    nearestNeighbourFill(map.elevation, map.observed);
  }
  map.fill_ms = nowMs() - fill_start;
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

namespace {

const ElevationMapParams& validated(const ElevationMapParams& params) {
  params.validate();
  return params;
}

// The bits a span of keys needs.
int bitWidth(unsigned v) {
  return v == 0 ? 0 : 32 - __builtin_clz(v);
}

}  // namespace

ElevationMapper::ElevationMapper(const ElevationMapParams& params)
    : params_(validated(params)),
      tree_(std::make_unique<ElevationOcTree>(params_.octree_resolution)),
      window_(std::make_unique<ColumnWindow>(params_.windowColumns())),
      resolution_factor_(1.0 / params_.octree_resolution),
      filter_(static_cast<float>(params_.voxel_leaf_size)),
      tracker_(params_) {}

ElevationMapper::~ElevationMapper() = default;

int ElevationMapper::keyOf(double coordinate) const {
  return static_cast<int>(std::floor(resolution_factor_ * coordinate)) + 32768;
}

InsertStats ElevationMapper::insertCloud(const Eigen::Ref<const PointMatrix>& points_world,
                                         const RobotPose& pose,
                                         const std::optional<Eigen::Vector3d>& sensor_origin,
                                         std::optional<double> stamp) {
  requireRepresentable(pose);
  if (sensor_origin && !sensor_origin->allFinite()) {
    throw std::invalid_argument("ElevationMapper: the sensor origin is not finite");
  }
  if (stamp && !std::isfinite(*stamp)) {
    throw std::invalid_argument("ElevationMapper: the cloud's stamp is not finite");
  }
  const double start = nowMs();
  InsertStats stats;
  stats.input_points = static_cast<std::size_t>(points_world.rows());
  const double ground = pose.z - params_.robot_frame_height;
  const double self_r2 = params_.self_filter_radius * params_.self_filter_radius;
  // Within the keys OctoMap has (coordToKeyChecked), with a voxel to spare for centroids.
  const double range = params_.octree_resolution * 32767.0;

  kept_.clear();
  kept_.reserve(stats.input_points);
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
    if (std::abs(x) >= range || std::abs(y) >= range || std::abs(z) >= range) {
      ++stats.out_of_range;
      continue;
    }
    const double dx = x - pose.x, dy = y - pose.y;
    if (dx * dx + dy * dy < self_r2) {
      ++stats.self_filtered;
      continue;
    }
    kept_.emplace_back(x, y, z);
  }
  return insertKept(stats, pose, start, sensor_origin, stamp);
}

InsertStats ElevationMapper::insertCloud(const pcl::PointCloud<pcl::PointXYZ>& cloud_world,
                                         const RobotPose& pose,
                                         const std::optional<Eigen::Vector3d>& sensor_origin,
                                         std::optional<double> stamp) {
  // One filtering path: view the PCL points (x, y, z, padding) as an N x 3 strided matrix.
  using Stride = Eigen::Stride<Eigen::Dynamic, 1>;
  const Eigen::Index stride = sizeof(pcl::PointXYZ) / sizeof(float);
  Eigen::Map<const PointMatrix, 0, Stride> view(
      cloud_world.empty() ? nullptr : &cloud_world.points[0].x,
      static_cast<Eigen::Index>(cloud_world.size()), 3, Stride(stride, 1));
  return insertCloud(view, pose, sensor_origin, stamp);
}

InsertStats ElevationMapper::insertKept(InsertStats stats, const RobotPose& pose, double start_ms,
                                        const std::optional<Eigen::Vector3d>& sensor_origin,
                                        std::optional<double> stamp) {
  const std::vector<Eigen::Vector3f>& centroids = filter_.filter(kept_);
  stats.after_voxel_filter = centroids.size();
  const double insert_start = nowMs();
  stats.filter_ms = insert_start - start_ms;

  const bool clearing = sensor_origin && params_.clearing_rays > 0;
  double clear_start = nowMs();
  if (clearing) castRays(centroids, pose, *sensor_origin, stats);
  stats.clear_ms = nowMs() - clear_start;
  forgotten_.clear();
  if (clearing && stamp && params_.motion_min_travel > 0) {
    followMotion(centroids, pose, *stamp, stats);
  }

  // One occupancy update per voxel and scan (as OctoMap's own insertPointCloud does), carrying
  // the highest centroid that fell into the voxel, in key order (x, y, z).
  std::vector<KeyedVoxelHit>& keyed = keyed_hits_;
  keyed.clear();
  unsigned lo[3] = {0xFFFF, 0xFFFF, 0xFFFF}, hi[3] = {0, 0, 0};
  for (const Eigen::Vector3f& p : centroids) {
    int k[3];
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      k[a] = keyOf(p[a]);
      inside = inside && k[a] >= 0 && k[a] <= 0xFFFF;
    }
    if (!inside) continue;  // as coordToKeyChecked
    const octomap::OcTreeKey key(k[0], k[1], k[2]);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min<unsigned>(lo[a], key[a]);
      hi[a] = std::max<unsigned>(hi[a], key[a]);
    }
    keyed.push_back(KeyedVoxelHit{0, VoxelHit{key, p.z(), p.z()}});
  }
  int bits[3] = {0, 0, 0};
  for (int a = 0; a < 3 && !keyed.empty(); ++a) bits[a] = bitWidth(hi[a] - lo[a]);
  for (KeyedVoxelHit& k : keyed) {
    k.key = (std::uint64_t(k.hit.key[0] - lo[0]) << (bits[1] + bits[2])) |
            (std::uint64_t(k.hit.key[1] - lo[1]) << bits[2]) | std::uint64_t(k.hit.key[2] - lo[2]);
  }
  radixSortByKey(keyed, keyed_scratch_, bits[0] + bits[1] + bits[2]);
  hits_.clear();
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    if (i > 0 && keyed[i].key == keyed[i - 1].key) {
      hits_.back().z = std::max(hits_.back().z, keyed[i].hit.z);
      hits_.back().z_min = std::min(hits_.back().z_min, keyed[i].hit.z_min);
    } else {
      hits_.push_back(keyed[i].hit);
    }
  }
  stats.voxels_updated = hits_.size();

  stats.leaves_read += followWith(pose);
  ColumnWindow& window = *window_;
  const ElevationOcTree& tree = *tree_;
  tree_->hitSorted(hits_, [&](const octomap::OcTreeKey& key, bool was_occupied, float old_max_z,
                              float old_min_z, const ElevationOcTreeNode& node) {
    if (!window.contains(key[0], key[1])) return;
    if (was_occupied && (node.max_z < old_max_z || node.min_z > old_min_z)) {
      window.markDirty(key[0], key[1]);  // its old top or bottom may have been the column's
    } else if (tree.isNodeOccupied(node)) {
      window.at(key[0], key[1]).add(key[2], node.max_z, node.min_z);
    }
  });
  clear_start = nowMs();
  if (clearing) clearContradicted(pose, stats);
  stats.clear_ms += nowMs() - clear_start;
  tree_->deleteFartherThan(pose.x, pose.y, params_.keep_radius,
                           [&](double x, double y) { window.markDirty(keyOf(x), keyOf(y)); });
  stats.insert_ms = nowMs() - insert_start - stats.clear_ms;
  return stats;
}

void ElevationMapper::followMotion(const std::vector<Eigen::Vector3f>& centroids,
                                   const RobotPose& pose, double stamp, InsertStats& stats) {
  const std::vector<BandCluster> clusters =
      bandClusters(centroids, params_, [this](double v) { return keyOf(v); });
  stats.motion_clusters = clusters.size();
  tracker_.update(clusters, stamp);
  stats.leaves_read += followWith(pose);  // summaries up to date, and the columns in the window
  const double window = params_.motion_trail_time;
  for (auto it = contradicted_.begin(); it != contradicted_.end();) {
    it = (stamp - it->second > window || it->second > stamp) ? contradicted_.erase(it)
                                                             : std::next(it);
  }
  // A column is contradicted where this cloud's rays pass below its top by more than the band's
  // lowest height: what stood in the band there has gone. Static terrain is not (a ray below its
  // top would have hit it), but for rays grazing far-off slopes by a voxel or so.
  const double tol = std::max(params_.clearing_tolerance, params_.motion_band_min);
  const auto note = [&](const ColumnKey& c) {
    if (!window_->contains(c.kx, c.ky)) return false;
    const ColumnSummary& summary = window_->at(c.kx, c.ky);
    const int i = floor_.index(keyCentre(c.kx), keyCentre(c.ky));
    if (i >= 0 && !summary.empty() &&
        summary.top > floor_.through[static_cast<std::size_t>(i)] + tol) {
      contradicted_[c.id()] = stamp;
    }
    return contradicted_.count(c.id()) > 0;
  };
  // Every track's columns are noted from its first cloud on: by the time it has travelled far
  // enough to move, clearing may have taken the tops of the first columns it left.
  for (std::size_t i = 0; i < tracker_.tracks().size(); ++i) {
    const MotionTrack& track = tracker_.tracks()[i];
    if (track.last_stamp != stamp) continue;
    std::size_t evidence = 0;
    for (const ColumnKey& c : tracker_.leftBy(i)) evidence += note(c);
    for (const ColumnKey& c : track.footprint) evidence += note(c);
    if (!track.moving) continue;
    if (!track.confirmed && evidence >= kMinEvidence) tracker_.confirm(i);
    if (tracker_.tracks()[i].confirmed) forgetColumns(tracker_.release(i), pose, stats);
  }
  stats.moving_tracks = tracker_.confirmedTracks();
}

void ElevationMapper::forgetColumns(const std::vector<ColumnKey>& columns, const RobotPose& pose,
                                    InsertStats& stats) {
  const double h = tree_->getResolution() / 4.0;
  const double ground = pose.z - params_.robot_frame_height;
  const double z_lo = ground + params_.min_relative_z, z_hi = ground + params_.max_relative_z;
  std::vector<octomap::OcTreeKey> doomed;
  for (const ColumnKey& column : columns) {
    if (column.kx < 0 || column.ky < 0 || column.kx > 0xFFFF || column.ky > 0xFFFF) continue;
    // Only where rays showed it gone within motion_trail_time (contradicted_): a column in a
    // shadow (a wall behind the obstacle) may merely be out of sight.
    if (contradicted_.count(column.id()) == 0) continue;
    doomed.clear();
    tree_->forEachOccupiedLeaf(keyCentre(column.kx) - h, keyCentre(column.kx) + h,
                               keyCentre(column.ky) - h, keyCentre(column.ky) + h, z_lo, z_hi,
                               [&](double x, double y, double z, double, const auto&) {
                                 doomed.emplace_back(keyOf(x), keyOf(y), keyOf(z));
                               });
    if (doomed.empty()) continue;
    for (const octomap::OcTreeKey& key : doomed) tree_->deleteVoxel(key);
    if (window_->contains(column.kx, column.ky)) window_->markDirty(column.kx, column.ky);
    stats.leaves_forgotten += doomed.size();
    ++stats.columns_forgotten;
    forgotten_.emplace_back(keyCentre(column.kx), keyCentre(column.ky));
  }
}

std::size_t ElevationMapper::readColumns(int kx_lo, int kx_hi, int ky_lo, int ky_hi) const {
  kx_lo = std::max(kx_lo, 0);
  ky_lo = std::max(ky_lo, 0);
  kx_hi = std::min(kx_hi, 0xFFFF);
  ky_hi = std::min(ky_hi, 0xFFFF);
  if (kx_lo > kx_hi || ky_lo > ky_hi) return 0;
  const double res = tree_->getResolution();
  const double inf = std::numeric_limits<double>::infinity();
  std::size_t leaves = 0;
  ColumnWindow& window = *window_;
  tree_->forEachOccupiedLeaf(
      keyCentre(kx_lo) - res / 4, keyCentre(kx_hi) + res / 4, keyCentre(ky_lo) - res / 4,
      keyCentre(ky_hi) + res / 4, -inf, inf,
      [&](double x, double y, double z, double size, const ElevationOcTreeNode& node) {
        ++leaves;
        if (size < 1.5 * res) {
          const int kx = keyOf(x), ky = keyOf(y);
          if (kx >= kx_lo && kx <= kx_hi && ky >= ky_lo && ky <= ky_hi) {
            window.at(kx, ky).add(keyOf(z), node.max_z, node.min_z);
          }
          return;
        }
        // A leaf larger than a voxel (a pruned tree; this mapper never prunes): each of its
        // columns inside the rectangle, with its lowest and highest voxel layer.
        const int half = static_cast<int>(std::lround(size / res)) / 2;
        const int cx = keyOf(x), cy = keyOf(y), cz = keyOf(z);
        for (int ky = std::max(ky_lo, cy - half); ky <= std::min(ky_hi, cy + half - 1); ++ky) {
          for (int kx = std::max(kx_lo, cx - half); kx <= std::min(kx_hi, cx + half - 1); ++kx) {
            window.at(kx, ky).add(static_cast<std::uint16_t>(cz - half), node.max_z, node.min_z);
            window.at(kx, ky).add(static_cast<std::uint16_t>(cz + half - 1), node.max_z,
                                  node.min_z);
          }
        }
      });
  return leaves;
}

std::size_t ElevationMapper::followWith(const RobotPose& pose) const {
  std::size_t leaves = 0;
  window_->centreOn(keyOf(pose.x), keyOf(pose.y), [&](const ColumnWindow::Rect& r) {
    leaves += readColumns(r.kx_lo, r.kx_hi, r.ky_lo, r.ky_hi);
  });
  window_->rereadDirty([&](int kx, int ky) { leaves += readColumns(kx, kx, ky, ky); });
  return leaves;
}

std::optional<std::pair<float, float>> ElevationMapper::columnInBand(int kx, int ky, double z_lo,
                                                                     double z_hi,
                                                                     std::size_t& leaves) const {
  const double q = tree_->getResolution() / 4.0;
  std::optional<std::pair<float, float>> heights;  // (top, bottom)
  tree_->forEachOccupiedLeaf(keyCentre(kx) - q, keyCentre(kx) + q, keyCentre(ky) - q,
                             keyCentre(ky) + q, z_lo, z_hi,
                             [&](double, double, double, double, const ElevationOcTreeNode& node) {
                               ++leaves;
                               if (!heights) {
                                 heights.emplace(node.max_z, node.min_z);
                               } else {
                                 heights->first = std::max(heights->first, node.max_z);
                                 heights->second = std::min(heights->second, node.min_z);
                               }
                             });
  return heights;
}

int ElevationMapper::RayFloor::index(double x, double y) const {
  const int ix = static_cast<int>(std::floor((x - x0) / res));
  const int iy = static_cast<int>(std::floor((y - y0) / res));
  return (ix < 0 || iy < 0 || ix >= side || iy >= side) ? -1 : iy * side + ix;
}

void ElevationMapper::castRays(const std::vector<Eigen::Vector3f>& endpoints, const RobotPose& pose,
                               const Eigen::Vector3d& origin, InsertStats& stats) {
  // The lowest height at which a ray of this cloud crossed each OctoMap column (res x res [m])
  // of the square the grid reaches into, each ray counting with its highest point inside the
  // column (so a voxel's top above it is above the ray wherever in the column it lies).
  const double res = tree_->getResolution();
  const double reach = geometry().halfDiagonal();
  RayFloor& rays_floor = floor_;
  rays_floor.res = res;
  rays_floor.side = static_cast<int>(std::ceil(2.0 * reach / res)) + 1;
  rays_floor.x0 = pose.x - reach;
  rays_floor.y0 = pose.y - reach;
  const int side = rays_floor.side;
  const double x0 = rays_floor.x0, y0 = rays_floor.y0;
  std::vector<float>& floor = rays_floor.height;
  floor.assign(static_cast<std::size_t>(side) * side, std::numeric_limits<float>::infinity());
  std::vector<float>& through = rays_floor.through;
  through.assign(floor.size(), std::numeric_limits<float>::infinity());
  const auto column = [&](double x, double y) { return rays_floor.index(x, y); };
  std::vector<std::size_t>& inside = clear_inside_;  // endpoints inside the grid's reach
  inside.clear();
  for (std::size_t i = 0; i < endpoints.size(); ++i) {
    if (column(endpoints[i].x(), endpoints[i].y()) >= 0) inside.push_back(i);
  }
  const std::size_t rays = std::min(inside.size(), static_cast<std::size_t>(params_.clearing_rays));
  for (std::size_t r = 0; r < rays; ++r) {
    const Eigen::Vector3f& p = endpoints[inside[r * inside.size() / rays]];
    const double dx = p.x() - origin.x(), dy = p.y() - origin.y(), dz = p.z() - origin.z();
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
    const double t_cut = 1.0 - 1.5 * res / length;  // 1.5 columns short of the end
    double t_in = 0;
    while (t_in < 1.0) {
      const double t_out = std::min({tx, ty, 1.0});
      if (ix >= 0 && iy >= 0 && ix < side && iy < side) {
        const std::size_t i = static_cast<std::size_t>(iy) * side + ix;
        const float highest = static_cast<float>(origin.z() + dz * (dz > 0 ? t_out : t_in));
        floor[i] = std::min(floor[i], highest);
        if (t_out <= t_cut) through[i] = std::min(through[i], highest);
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
}

void ElevationMapper::clearContradicted(const RobotPose& pose, InsertStats& stats) {
  // Every occupied voxel whose top lies more than clearing_tolerance above a ray that crossed
  // its column is contradicted: on terrain, a thing reaching that high would have stopped it.
  // Only columns whose summary reaches that high can hold one; their voxels are read.
  const double res = tree_->getResolution();
  const double reach = geometry().halfDiagonal();
  const std::vector<float>& floor = floor_.height;
  const auto column = [&](double x, double y) { return floor_.index(x, y); };
  std::vector<octomap::OcTreeKey> missed;
  std::vector<std::pair<octomap::OcTreeKey, float>> lowered;
  const double tol = params_.clearing_tolerance;
  const double ground = pose.z - params_.robot_frame_height;
  const double z_lo = ground + params_.min_relative_z, z_hi = ground + params_.max_relative_z;
  const double h = res / 2.0;
  const int kx_lo = keyOf(pose.x - reach - h), kx_hi = keyOf(pose.x + reach + h);
  const int ky_lo = keyOf(pose.y - reach - h), ky_hi = keyOf(pose.y + reach + h);
  const auto hit_top = [&](const octomap::OcTreeKey& key) -> const VoxelHit* {
    const auto it = std::lower_bound(
        hits_.begin(), hits_.end(), key, [](const VoxelHit& a, const octomap::OcTreeKey& k) {
          return std::make_tuple(a.key[0], a.key[1], a.key[2]) < std::make_tuple(k[0], k[1], k[2]);
        });
    return (it != hits_.end() && it->key == key) ? &*it : nullptr;
  };
  for (int ky = ky_lo; ky <= ky_hi; ++ky) {
    window_->forEachInRow(ky, kx_lo, kx_hi, [&](int kx, const ColumnSummary& summary) {
      if (summary.empty()) return;
      const int c = column(keyCentre(kx), keyCentre(ky));
      if (c < 0 || !(summary.top > floor[c] + tol)) return;
      tree_->forEachOccupiedLeaf(
          keyCentre(kx) - h / 2, keyCentre(kx) + h / 2, keyCentre(ky) - h / 2,
          keyCentre(ky) + h / 2, z_lo, z_hi,
          [&](double x, double y, double z, double, const ElevationOcTreeNode& node) {
            ++stats.leaves_read;
            if (!(node.max_z > floor[c] + tol)) return;
            const octomap::OcTreeKey key(keyOf(x), keyOf(y), keyOf(z));
            const VoxelHit* hit = hit_top(key);
            if (hit == nullptr) {
              missed.push_back(key);
            } else if (hit->z <= floor[c] + tol) {  // hit lower down this time: the new top
              lowered.emplace_back(key, hit->z);
            }
          });
    });
  }
  for (const octomap::OcTreeKey& key : missed) {
    tree_->updateNode(key, false, true);
    window_->markDirty(key[0], key[1]);
  }
  for (const auto& [key, top] : lowered) {
    tree_->search(key)->max_z = top;
    window_->markDirty(key[0], key[1]);
  }
  stats.voxels_cleared = missed.size() + lowered.size();
}

ElevationMap ElevationMapper::emptyMap(const RobotPose& pose) const {
  requireRepresentable(pose);
  ElevationMap map;
  map.geometry = geometry();
  map.pose = pose;
  map.reference_z = pose.z - params_.robot_frame_height;
  const int n = map.geometry.size;
  map.moving = MaskGrid::Constant(n, n, false);
  const double cos_yaw = std::cos(pose.yaw), sin_yaw = std::sin(pose.yaw);
  for (const MotionTrack& track : tracker_.tracks()) {
    if (!track.confirmed || track.last_stamp != tracker_.lastStamp()) continue;
    for (const ColumnKey& column : track.footprint) {
      const auto [row, col] = cellOfColumn(map, cos_yaw, sin_yaw, column.kx, column.ky);
      if (map.geometry.contains(row, col)) map.moving(row, col) = true;
    }
  }
  return map;
}

void ElevationMapper::depositColumn(const ElevationMap& map, double cos_yaw, double sin_yaw, int kx,
                                    int ky, float value, float column_span, Grid& top,
                                    Grid& span) const {
  const auto [row, col] = cellOfColumn(map, cos_yaw, sin_yaw, kx, ky);
  if (!map.geometry.contains(row, col)) return;
  top(row, col) = std::max(top(row, col), value);
  span(row, col) = std::max(span(row, col), column_span);
}

std::pair<int, int> ElevationMapper::cellOfColumn(const ElevationMap& map, double cos_yaw,
                                                  double sin_yaw, int kx, int ky) const {
  const double dx = keyCentre(kx) - map.pose.x, dy = keyCentre(ky) - map.pose.y;
  return {map.geometry.forwardToRow(cos_yaw * dx + sin_yaw * dy),
          map.geometry.leftToCol(-sin_yaw * dx + cos_yaw * dy)};
}

ElevationMap ElevationMapper::extract(const RobotPose& pose) const {
  const double start = nowMs();
  ElevationMap map = emptyMap(pose);
  const int n = map.geometry.size;
  map.leaves_visited += followWith(pose);

  Grid top = Grid::Constant(n, n, kNone), span = Grid::Zero(n, n);
  const double cos_yaw = std::cos(pose.yaw), sin_yaw = std::sin(pose.yaw);
  const double res = tree_->getResolution(), h = res / 2.0;
  const double reach = map.geometry.halfDiagonal();
  const double z_lo = map.reference_z + params_.min_relative_z;
  const double z_hi = map.reference_z + params_.max_relative_z;
  // The columns whose centres fall in the grid: per row of keys, the interval of x where the
  // heading-aligned square |forward|, |left| <= half_side holds (the grid reaches n/2 + 1/2
  // cells ahead: a cell more is to spare).
  const double half_side = (n / 2 + 1) * map.geometry.resolution;
  const int ky_lo = keyOf(pose.y - reach - h), ky_hi = keyOf(pose.y + reach + h);
  const auto add = [&](int kx, int ky, float z_top, float z_bottom) {
    depositColumn(map, cos_yaw, sin_yaw, kx, ky, static_cast<float>(z_top - map.reference_z),
                  z_top - z_bottom, top, span);
  };
  for (int ky = ky_lo; ky <= ky_hi; ++ky) {
    const double dy = keyCentre(ky) - pose.y;
    // forward = c dx + s dy, left = -s dx + c dy: each bound is an interval of dx.
    double dx_lo = -reach - h, dx_hi = reach + h;
    const auto bound = [&](double a, double b) {  // |a dx + b| <= half_side
      if (std::abs(a) < 1e-12) {
        if (std::abs(b) > half_side) dx_hi = dx_lo - 1;
        return;
      }
      const double u = (-half_side - b) / a, v = (half_side - b) / a;
      dx_lo = std::max(dx_lo, std::min(u, v));
      dx_hi = std::min(dx_hi, std::max(u, v));
    };
    bound(cos_yaw, sin_yaw * dy);
    bound(-sin_yaw, cos_yaw * dy);
    if (dx_lo > dx_hi) continue;
    const int kx_lo = keyOf(pose.x + dx_lo), kx_hi = keyOf(pose.x + dx_hi);
    window_->forEachInRow(ky, kx_lo, kx_hi, [&](int kx, const ColumnSummary& c) {
      ++map.columns_read;
      if (c.empty()) return;
      // Every occupied voxel of the column meets the band when its lowest and highest do.
      if (keyCentre(c.kz_lo) + h >= z_lo && keyCentre(c.kz_hi) - h <= z_hi) {
        add(kx, ky, c.top, c.bottom);
      } else if (const auto z = columnInBand(kx, ky, z_lo, z_hi, map.leaves_visited)) {
        add(kx, ky, z->first, z->second);
      }
    });
  }
  finishMap(map, top, std::move(span), start);
  return map;
}

ElevationMap ElevationMapper::extractReference(const RobotPose& pose) const {
  const double start = nowMs();
  ElevationMap map = emptyMap(pose);
  const double res = tree_->getResolution();
  const int n = map.geometry.size;

  // The highest and lowest point of every column within the grid's reach (world heights), from
  // its leaves; then each column at its key's centre, as extract() places it.
  std::unordered_map<std::uint32_t, std::pair<float, float>> columns;
  const auto gather = [&](double x, double y, const ElevationOcTreeNode& node) {
    const std::uint32_t id = (std::uint32_t(keyOf(x)) << 16) | std::uint32_t(keyOf(y));
    const auto [it, fresh] = columns.try_emplace(id, node.max_z, node.min_z);
    if (!fresh) {
      it->second.first = std::max(it->second.first, node.max_z);
      it->second.second = std::min(it->second.second, node.min_z);
    }
  };
  const double reach = map.geometry.halfDiagonal();
  tree_->forEachOccupiedLeaf(
      pose.x - reach, pose.x + reach, pose.y - reach, pose.y + reach,
      map.reference_z + params_.min_relative_z, map.reference_z + params_.max_relative_z,
      [&](double x, double y, double, double size, const ElevationOcTreeNode& node) {
        ++map.leaves_visited;
        if (size < 1.5 * res) {
          gather(x, y, node);
          return;
        }
        // A leaf larger than a voxel (a pruned tree; this mapper never prunes): its voxel
        // columns, only those within the grid's reach, so the work stays bounded.
        ++map.merged_leaves;
        const double x_lo = std::max(x - size / 2.0, pose.x - reach);
        const double x_hi = std::min(x + size / 2.0, pose.x + reach);
        const double y_lo = std::max(y - size / 2.0, pose.y - reach);
        const double y_hi = std::min(y + size / 2.0, pose.y + reach);
        for (double cx = x_lo + res / 2.0; cx < x_hi; cx += res) {
          for (double cy = y_lo + res / 2.0; cy < y_hi; cy += res) gather(cx, cy, node);
        }
      });
  Grid top = Grid::Constant(n, n, kNone), span = Grid::Zero(n, n);
  const double cos_yaw = std::cos(pose.yaw), sin_yaw = std::sin(pose.yaw);
  for (const auto& [id, heights] : columns) {
    const auto [z_top, z_bottom] = heights;
    depositColumn(map, cos_yaw, sin_yaw, static_cast<int>(id >> 16), static_cast<int>(id & 0xFFFFu),
                  static_cast<float>(z_top - map.reference_z), z_top - z_bottom, top, span);
  }
  finishMap(map, top, std::move(span), start);
  return map;
}

void ElevationMapper::clear() {
  tracker_.clear();
  contradicted_.clear();
  forgotten_.clear();
  tree_->clear();
  window_->clear();
}

std::size_t ElevationMapper::numLeaves() const {
  return tree_->getNumLeafNodes();
}

}  // namespace terp_costmap_layer
