// Point clouds -> persistent OctoMap in the world-fixed frame -> robot-centred elevation map E
// (paper Sec. IV-A: "we use Octomap ... to obtain the elevation map E^t of size 40 x 40").
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <unordered_map>
#include <vector>

#include "terp_costmap_layer/grid.h"
#include "terp_costmap_layer/motion_tracker.h"
#include "terp_costmap_layer/params.h"
#include "terp_costmap_layer/voxel_filter.h"

namespace terp_costmap_layer {

class ElevationOcTree;  // an OctoMap occupancy tree whose voxels also keep their highest point
class ColumnWindow;     // summaries of the OctoMap columns around the robot
struct VoxelHit;
struct KeyedVoxelHit;

/// What happened to the points of one insertCloud() call.
struct InsertStats {
  std::size_t input_points = 0;        ///< points handed in
  std::size_t non_finite = 0;          ///< dropped: a NaN or infinite coordinate
  std::size_t out_of_limits = 0;       ///< dropped: outside [min_relative_z, max_relative_z]
  std::size_t out_of_range = 0;        ///< dropped: beyond what the OctoMap represents
  std::size_t self_filtered = 0;       ///< dropped: within self_filter_radius of the robot
  std::size_t after_voxel_filter = 0;  ///< centroids left by the voxel filter (voxel_filter.h)
  std::size_t voxels_updated = 0;      ///< distinct OctoMap voxels they fell into (one update each)
  std::size_t clearing_rays = 0;       ///< rays cast from the sensor origin to clear
  std::size_t voxels_cleared = 0;      ///< distinct voxels those rays contradicted (a miss each)
  std::size_t leaves_read = 0;         ///< OctoMap leaves read to move or repair the column window
  std::size_t motion_clusters = 0;     ///< clusters of the obstacle band (motion_tracker.h)
  std::size_t moving_tracks = 0;       ///< confirmed moving tracks among those they continue
  std::size_t columns_forgotten = 0;   ///< columns a moving track left, forgotten
  std::size_t leaves_forgotten = 0;    ///< occupied voxels those columns held
  double filter_ms = 0.0;              ///< time spent in point checks and the voxel filter
  double insert_ms = 0.0;              ///< time spent in OctoMap updates and forgetting far regions
  double clear_ms = 0.0;               ///< time spent casting the clearing rays
};

/// A robot-centred, heading-aligned elevation map (indexing: grid.h).
struct ElevationMap {
  GridGeometry geometry;
  RobotPose pose;  ///< the pose it was extracted at
  double reference_z =
      0;              ///< [m] world height of the ground below the robot: pose.z - frame height
  Grid elevation;     ///< E [m]: max height per cell minus reference_z, NN-filled
  MaskGrid observed;  ///< true where at least one occupied voxel fell in the cell
  /// [m] per cell, the largest height span (highest minus lowest point) of one OctoMap column
  /// (octree_resolution square) among those in the cell; 0 where none was observed. A face
  /// inside the cell, such as a ditch's far wall, which the cell's highest point hides
  /// (faceCells(), terrain_features.h). Empty (0 x 0) for a map made elsewhere without columns,
  /// such as the simulator's ground-truth maps.
  Grid column_span;
  /// Cells a moving obstacle covers now (a column of a moving track's newest footprint,
  /// motion_tracker.h): kept as observed, but no source of the fill, so that the ground around
  /// a moving obstacle is not filled with its height.
  MaskGrid moving;
  double extract_ms = 0;  ///< time spent reading the OctoMap
  double fill_ms = 0;     ///< time spent in the nearest-neighbour fill
  /// Column summaries read (the work of extract(); at most windowColumns() squared).
  std::size_t columns_read = 0;
  /// Occupied OctoMap leaves read from the tree: to move the column window, to re-read columns
  /// whose voxels were freed, lowered or forgotten, or columns reaching out of the height band
  /// (extractReference(): every occupied leaf within the grid's reach).
  std::size_t leaves_visited = 0;
  /// Of those, leaves larger than one voxel (only a pruned tree has them; 0 here).
  std::size_t merged_leaves = 0;
};

/// The work of one extract() in elementary steps, whatever the machine: the column summaries
/// under the grid (the same count wherever the robot is, at most windowColumns() squared) plus
/// the OctoMap leaves read to re-read columns whose voxels were freed, lowered or forgotten.
inline std::size_t extractionWork(const ElevationMap& map) {
  return map.columns_read + map.leaves_visited;
}

/// Accumulates clouds in an OctoMap OcTree that lives in the world-fixed (odom) frame and
/// persists across calls, and reads robot-centred maximum-elevation grids from it.
///
/// Call order: construct, then any interleaving of insertCloud() and extract(). Not thread-safe
/// (extract() is const but moves the column window below).
/// Each insertCloud() downsamples the cloud to leaf centroids (voxel_filter.h, PCL's VoxelGrid
/// semantics), marks the voxel of every centroid occupied (one OctoMap hit per voxel and cloud,
/// in key order, each descent starting where the previous one branched off) and deletes the map
/// farther than keep_radius from the robot, which bounds memory.
/// A window of windowColumns() x windowColumns() OctoMap columns around the robot keeps, per
/// column, the highest and lowest point and the z-key range of its occupied voxels, updated as
/// voxels are hit, and re-read from the tree where a voxel was freed, lowered or forgotten and
/// where the window moves on (a row or column of slots per octree_resolution travelled). extract()
/// reads those summaries instead of walking the tree; the result is the tree walk's
/// (extractReference()), which the gtests check on random sequences.
/// Every voxel also keeps the highest and the lowest point that fell into it, so heights are not
/// quantised to the voxel size: E(cell) is the highest point of the occupied voxels whose centres
/// fall in the cell, ElevationMap::column_span the largest height span of one of their columns.
/// A voxel that was free before a hit starts its highest and lowest point afresh.
///
/// Clearing (when the cloud comes with its sensor origin and clearing_rays > 0): rays from the
/// origin to up to clearing_rays of the filtered points inside the grid's reach (evenly spread
/// over the cloud) record, for every OctoMap column (res x res) they cross, the lowest height at
/// which one crossed it (each ray at its highest point inside the column, the column it ends in
/// included: a voxel this cloud hit keeps its hit, see below). An occupied voxel whose
/// top lies more than clearing_tolerance above that height is contradicted: on terrain (a height
/// field), anything reaching that high in the column would have stopped the ray. It gets one
/// OctoMap miss per cloud, or, if this cloud hit it lower down, takes this cloud's highest point
/// as its top. Rays that graze the ground pass above its top and clear nothing, so static
/// terrain is not eroded; overhangs a ray passes under (branches, a canopy) are cleared too,
/// which a robot driving beneath them wants. With OctoMap's default hit (+0.85 log-odds) and
/// miss (-0.41), clamped at 3.5, a voxel seen in one cloud is free after 3 contradicting clouds,
/// one seen in ten or more after 9. Points in columns no ray crosses (behind the robot's view)
/// stay until forgotten.
///
/// Motion (when the cloud comes with its stamp and its sensor origin, clearing_rays > 0 and
/// motion_min_travel > 0): the clusters of the cloud's obstacle band are followed from cloud to
/// cloud (MotionTracker). Every column a track covers is watched: once this cloud's rays pass
/// through it (short of the last 1.5 columns before their ends) more than
/// max(clearing_tolerance, motion_band_min) below its top, what stood there has gone. A track
/// whose centroid travels (MotionTrack::moving) and that has left kMinEvidence such columns is
/// a moving obstacle (confirmed). Before the cloud's hits go in, every voxel of the watched
/// columns a confirmed track has left is deleted: clearing cannot take them all, since a moving
/// obstacle's lowest voxel reaches above the rays that pass it to the ground, and would stay as
/// a trail of steps behind it. A forgotten column is unobserved until a point falls in it again;
/// forgottenColumns() says which, for the cost-map's memory. Where a confirmed track stands now
/// stays in the map (ElevationMap::moving): a planner without other obstacle input sees it.
/// The ring hits of a hillside travel with the robot as a walker would, but rays never pass
/// below the top of static terrain, so they are never confirmed (the gtests drive over hills).
class ElevationMapper {
 public:
  /// Throws ParameterError if `params` is invalid.
  explicit ElevationMapper(const ElevationMapParams& params);
  ~ElevationMapper();
  ElevationMapper(const ElevationMapper&) = delete;
  ElevationMapper& operator=(const ElevationMapper&) = delete;

  /// Inserts N x 3 points [m] given in the world-fixed frame, observed from `pose`.
  /// Non-finite points are dropped and counted. Throws std::invalid_argument, saying why, for a
  /// pose that is not finite or lies beyond what the OctoMap can represent (+-32768 voxels of
  /// octree_resolution from the origin, less the grid's half-diagonal); extract() too.
  /// `sensor_origin` [m, world frame], where the cloud was seen from, enables clearing (see the
  /// class comment); without it nothing is cleared. `stamp` [s], when it was taken, enables
  /// motion tracking; without it nothing is tracked. Throws std::invalid_argument for a stamp
  /// that is not finite.
  InsertStats insertCloud(const Eigen::Ref<const PointMatrix>& points_world, const RobotPose& pose,
                          const std::optional<Eigen::Vector3d>& sensor_origin = std::nullopt,
                          std::optional<double> stamp = std::nullopt);
  /// Same, for a PCL cloud (as the ROS adapter receives it).
  InsertStats insertCloud(const pcl::PointCloud<pcl::PointXYZ>& cloud_world, const RobotPose& pose,
                          const std::optional<Eigen::Vector3d>& sensor_origin = std::nullopt,
                          std::optional<double> stamp = std::nullopt);
  /// The centres [m, world x, y] of the columns the last insertCloud() forgot.
  const std::vector<Eigen::Vector2d>& forgottenColumns() const { return forgotten_; }
  /// The tracks of the obstacle band's clusters (motion_tracker.h).
  const MotionTracker& motionTracker() const { return tracker_; }
  /// A moving track is confirmed once this many of the columns it covered were contradicted
  /// by rays within motion_trail_time (what stood there has gone).
  static constexpr std::size_t kMinEvidence = 3;

  /// The n x n grid of maximum occupied height per cell around `pose`, heading-aligned, relative
  /// to the ground below the robot, with unobserved cells filled from their nearest observed
  /// neighbour. With nothing observed, E is all zero and `observed` all false.
  ElevationMap extract(const RobotPose& pose) const;
  /// The same map by walking every occupied leaf of the tree within the grid's reach, as the
  /// mapper did before the column window: the reference the tests compare extract() with.
  ElevationMap extractReference(const RobotPose& pose) const;

  /// Forgets everything.
  void clear();
  /// Number of OctoMap leaves currently stored (memory indicator).
  std::size_t numLeaves() const;
  const ElevationMapParams& params() const { return params_; }
  GridGeometry geometry() const { return {params_.grid_size, params_.resolution}; }

 private:
  InsertStats insertKept(InsertStats stats, const RobotPose& pose, double start_ms,
                         const std::optional<Eigen::Vector3d>& sensor_origin,
                         std::optional<double> stamp);
  // Follows the band's clusters (MotionTracker), confirms the moving tracks whose columns rays
  // contradict, and forgets what the confirmed ones left.
  void followMotion(const std::vector<Eigen::Vector3f>& centroids, const RobotPose& pose,
                    double stamp, InsertStats& stats);
  // Deletes every occupied voxel of those `columns` that rays contradicted within
  // motion_trail_time (contradicted_), within the mapper's height band around `pose`.
  void forgetColumns(const std::vector<ColumnKey>& columns, const RobotPose& pose,
                     InsertStats& stats);
  // The lowest height at which this cloud's clearing rays crossed each OctoMap column of the
  // square the grid reaches into (+inf where none did): floor_.
  void castRays(const std::vector<Eigen::Vector3f>& endpoints, const RobotPose& pose,
                const Eigen::Vector3d& origin, InsertStats& stats);
  // Misses the voxels that reach above floor_ (clearing), after this cloud's hits.
  void clearContradicted(const RobotPose& pose, InsertStats& stats);
  void requireRepresentable(const RobotPose& pose) const;
  // A map at `pose` with nothing in it yet (geometry, pose, reference height, the cells moving
  // obstacles cover); refuses a pose requireRepresentable() refuses.
  ElevationMap emptyMap(const RobotPose& pose) const;
  // Raises top(cell) to `value` and span(cell) to `column_span` for the cell of `map` (turned by
  // yaw's cos and sin) that column (kx, ky)'s centre falls in, if the grid has it: the placement
  // extract() and extractReference() must share to agree.
  void depositColumn(const ElevationMap& map, double cos_yaw, double sin_yaw, int kx, int ky,
                     float value, float column_span, Grid& top, Grid& span) const;
  // The (row, col) of `map` column (kx, ky)'s centre falls in (maybe outside the grid).
  std::pair<int, int> cellOfColumn(const ElevationMap& map, double cos_yaw, double sin_yaw, int kx,
                                   int ky) const;
  // Moves the window onto the pose's column and re-reads dirty columns; returns leaves read.
  std::size_t followWith(const RobotPose& pose) const;
  // Adds the occupied voxels of the key rectangle to the window; returns the leaves read.
  std::size_t readColumns(int kx_lo, int kx_hi, int ky_lo, int ky_hi) const;
  // The highest and the lowest point of column (kx, ky)'s occupied voxels that meet
  // [z_lo, z_hi], if any, read from the tree.
  std::optional<std::pair<float, float>> columnInBand(int kx, int ky, double z_lo, double z_hi,
                                                      std::size_t& leaves) const;
  // OctoMap's key of a coordinate (OcTreeBaseImpl::coordToKey's formula, unchecked, any int),
  // and the centre of the voxel of a key (keyToCoord's formula, for any int: the window may
  // reach beyond the keys OctoMap has).
  int keyOf(double coordinate) const;
  double keyCentre(int key) const {
    return (double(key - 32768) + 0.5) * params_.octree_resolution;
  }

  ElevationMapParams params_;
  std::unique_ptr<ElevationOcTree> tree_;
  std::unique_ptr<ColumnWindow> window_;  // mutable state behind extract()
  double resolution_factor_;              // 1 / octree_resolution, as OctoMap's
  VoxelCentroidFilter filter_;
  // Per-cloud buffers, kept so that steady state allocates nothing.
  std::vector<Eigen::Vector3f> kept_;
  std::vector<VoxelHit> hits_;
  std::vector<KeyedVoxelHit> keyed_hits_, keyed_scratch_;
  struct RayFloor {
    double x0 = 0, y0 = 0, res = 1;
    int side = 0;
    std::vector<float> height;  ///< row-major, side x side
    /// The same over the columns rays passed through: short of the last 1.5 before their end
    /// (the end column holds the hit, its neighbour may hold the rest of the surface hit).
    std::vector<float> through;
    int index(double x, double y) const;  ///< of the column holding (x, y); -1 outside
  };
  RayFloor floor_;
  std::vector<std::size_t> clear_inside_;
  MotionTracker tracker_;
  std::vector<Eigen::Vector2d> forgotten_;
  std::unordered_map<std::int64_t, double>
      contradicted_;  ///< ColumnKey::id() -> when rays last did
};

}  // namespace terp_costmap_layer
