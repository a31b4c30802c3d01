// Point clouds -> persistent OctoMap in the world-fixed frame -> robot-centred elevation map E
// (paper Sec. IV-A: "we use Octomap ... to obtain the elevation map E^t of size 40 x 40").
#pragma once

#include <cstddef>
#include <memory>
#include <optional>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <octomap/OcTreeKey.h>
#include <unordered_map>

#include "terp_costmap_layer/grid.h"
#include "terp_costmap_layer/params.h"

namespace terp_costmap_layer {

class ElevationOcTree;  // an OctoMap occupancy tree whose voxels also keep their highest point

/// What happened to the points of one insertCloud() call.
struct InsertStats {
  std::size_t input_points = 0;        ///< points handed in
  std::size_t non_finite = 0;          ///< dropped: a NaN or infinite coordinate
  std::size_t out_of_limits = 0;       ///< dropped: outside [min_relative_z, max_relative_z]
  std::size_t self_filtered = 0;       ///< dropped: within self_filter_radius of the robot
  std::size_t after_voxel_filter = 0;  ///< points left by the PCL voxel filter
  std::size_t voxels_updated = 0;      ///< distinct OctoMap voxels they fell into (one update each)
  std::size_t clearing_rays = 0;       ///< rays cast from the sensor origin to clear
  std::size_t voxels_cleared = 0;      ///< distinct voxels those rays contradicted (a miss each)
  double filter_ms = 0.0;              ///< time spent in point checks and the voxel filter
  double insert_ms = 0.0;              ///< time spent in OctoMap updates and forgetting far regions
  double clear_ms = 0.0;               ///< time spent casting the clearing rays
};

/// A robot-centred, heading-aligned elevation map (indexing: grid.h).
struct ElevationMap {
  GridGeometry geometry;
  RobotPose pose;  ///< the pose it was extracted at
  double reference_z =
      0;                  ///< [m] world height of the ground below the robot: pose.z - frame height
  Grid elevation;         ///< E [m]: max height per cell minus reference_z, NN-filled
  MaskGrid observed;      ///< true where at least one occupied voxel fell in the cell
  double extract_ms = 0;  ///< time spent reading the OctoMap
  double fill_ms = 0;     ///< time spent in the nearest-neighbour fill
  /// Occupied OctoMap leaves read within the grid's reach (the work extract() did).
  std::size_t leaves_visited = 0;
  /// Of those, leaves larger than one voxel (only a pruned tree has them; 0 here).
  std::size_t merged_leaves = 0;
};

/// Accumulates clouds in an OctoMap OcTree that lives in the world-fixed (odom) frame and
/// persists across calls, and reads robot-centred maximum-elevation grids from it.
///
/// Call order: construct, then any interleaving of insertCloud() and extract(). Not thread-safe.
/// Each insertCloud() marks the voxel of every filtered point occupied (one OctoMap hit per voxel
/// and cloud) and deletes the map farther than keep_radius from the robot, which bounds memory.
/// Every voxel also keeps the highest point that fell into it, so heights are not quantised to
/// the voxel size: E(cell) is the highest point of the occupied voxels whose centres fall in the
/// cell. A voxel that was free before a hit starts its highest point afresh.
///
/// Clearing (when the cloud comes with its sensor origin and clearing_rays > 0): rays from the
/// origin to up to clearing_rays of the filtered points inside the grid's reach (evenly spread
/// over the cloud) record, for every OctoMap column (res x res) they cross, the lowest height at
/// which one crossed it, short of the last 1.5 columns before its end. An occupied voxel whose
/// top lies more than clearing_tolerance above that height is contradicted: on terrain (a height
/// field), anything reaching that high in the column would have stopped the ray. It gets one
/// OctoMap miss per cloud, or, if this cloud hit it lower down, takes this cloud's highest point
/// as its top. Rays that graze the ground pass above its top and clear nothing, so static
/// terrain is not eroded; overhangs a ray passes under (branches, a canopy) are cleared too,
/// which a robot driving beneath them wants. With OctoMap's default hit (+0.85 log-odds) and
/// miss (-0.41), clamped at 3.5, a voxel seen in one cloud is free after 3 contradicting clouds,
/// one seen in ten or more after 9. Points in columns no ray crosses (behind the robot's view)
/// stay until forgotten.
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
  /// class comment); without it nothing is cleared.
  InsertStats insertCloud(const Eigen::Ref<const PointMatrix>& points_world, const RobotPose& pose,
                          const std::optional<Eigen::Vector3d>& sensor_origin = std::nullopt);
  /// Same, for a PCL cloud (as the ROS adapter receives it).
  InsertStats insertCloud(const pcl::PointCloud<pcl::PointXYZ>& cloud_world, const RobotPose& pose,
                          const std::optional<Eigen::Vector3d>& sensor_origin = std::nullopt);

  /// The n x n grid of maximum occupied height per cell around `pose`, heading-aligned, relative
  /// to the ground below the robot, with unobserved cells filled from their nearest observed
  /// neighbour. With nothing observed, E is all zero and `observed` all false.
  ElevationMap extract(const RobotPose& pose) const;

  /// Forgets everything.
  void clear();
  /// Number of OctoMap leaves currently stored (memory indicator).
  std::size_t numLeaves() const;
  const ElevationMapParams& params() const { return params_; }
  GridGeometry geometry() const { return {params_.grid_size, params_.resolution}; }

 private:
  InsertStats insertFiltered(pcl::PointCloud<pcl::PointXYZ>::Ptr kept, InsertStats stats,
                             const RobotPose& pose, double filter_start_ms,
                             const std::optional<Eigen::Vector3d>& sensor_origin);
  void clearAlongRays(
      const pcl::PointCloud<pcl::PointXYZ>& endpoints,
      const std::unordered_map<octomap::OcTreeKey, float, octomap::OcTreeKey::KeyHash>& hit,
      const RobotPose& pose, const Eigen::Vector3d& origin, InsertStats& stats);
  void forgetFarRegions(const RobotPose& pose);
  void requireRepresentable(const RobotPose& pose) const;

  ElevationMapParams params_;
  std::unique_ptr<ElevationOcTree> tree_;
};

}  // namespace terp_costmap_layer
