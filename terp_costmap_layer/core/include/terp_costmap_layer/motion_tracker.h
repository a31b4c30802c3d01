// What moves is not terrain. The clusters of a cloud's obstacle band are followed from cloud to
// cloud; a cluster that travels, and leaves columns that rays then pass through below their old
// top, is a moving obstacle, and the OctoMap columns it has left (the trail its lowest voxels
// would otherwise leave: rays to the ground pass above them, so clearing cannot take them) are
// forgotten (ElevationMapper). Where it stands now stays in the map, so a planner without any
// other obstacle input still sees it; the planner's own obstacle frames predict its motion.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <functional>
#include <vector>

#include "terp_costmap_layer/params.h"

namespace terp_costmap_layer {

/// Two integer cell coordinates packed into one hash key.
inline std::int64_t packedKey(std::int64_t a, std::int64_t b) {
  return (a << 32) ^ (b & 0xFFFFFFFF);
}

/// An OctoMap column: the keys of its x and y (OctoMap's coordToKey formula).
struct ColumnKey {
  int kx = 0, ky = 0;
  std::int64_t id() const { return packedKey(kx, ky); }
  bool operator==(const ColumnKey& o) const { return kx == o.kx && ky == o.ky; }
  bool operator<(const ColumnKey& o) const { return kx < o.kx || (kx == o.kx && ky < o.ky); }
};

/// One cluster of a cloud's obstacle band.
struct BandCluster {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< mean of its points [m]
  Eigen::AlignedBox2d box;                             ///< of its points [m]
  std::size_t points = 0;
  /// The columns of its points and their eight neighbours, sorted, each once: the column of a
  /// lower point of the same object (below the band) lies within one of a band point's.
  std::vector<ColumnKey> footprint;
  double size() const { return box.isEmpty() ? 0.0 : box.diagonal().norm(); }
};

/// The clusters of the obstacle band of `points` [m, world]: the points whose height above the
/// local ground (the lowest of `points` within the 3 x 3 grid cells of side `resolution` around
/// each) lies within [motion_band_min, motion_band_max], linked where horizontally closer than
/// motion_cluster_gap (single linkage). `key` maps a coordinate to its column key.
std::vector<BandCluster> bandClusters(const std::vector<Eigen::Vector3f>& points,
                                      const ElevationMapParams& params,
                                      const std::function<int(double)>& key);

/// A cluster followed from cloud to cloud.
struct MotionTrack {
  int id = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< newest [m]
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< [m/s] over `path`; 0 with one sample
  double last_stamp = 0;                               ///< [s] when it was last seen
  /// Its centroid travelled as a walker's does (MotionTracker::kMinTrackTime); it stays so while
  /// followed. Kinematics alone: the hits of a LiDAR's rings on a hillside travel with the robot.
  bool moving = false;
  /// The mapper found the evidence (rays passing below the top of columns it covered) and
  /// confirmed it: a moving obstacle. Only confirmed tracks' columns are ever forgotten.
  bool confirmed = false;
  std::deque<std::pair<double, Eigen::Vector2d>> path;  ///< stamps and centroids, trail_time back
  std::vector<ColumnKey> footprint;                     ///< the newest cluster's
  /// Earlier footprints not yet released, with the stamps they were seen at (trail_time back).
  std::deque<std::pair<double, std::vector<ColumnKey>>> left;
};

/// Follows band clusters over clouds. Each cluster no larger than motion_max_size continues the
/// track whose predicted centroid (constant velocity) lies nearest, within motion_max_speed times
/// the time since that track was seen plus motion_cluster_gap; pairs are taken nearest first,
/// one cluster per track. Unmatched clusters start tracks; tracks unseen for kLostTime end.
/// Static hazards are never released: a column of any current cluster's footprint (a wall, a
/// slope, a moving thing's present place) is kept out of what release() returns.
class MotionTracker {
 public:
  static constexpr double kLostTime = 0.5;  ///< [s] a track unseen this long ends
  /// A track moves once, over its path (the last motion_trail_time), it has been followed at
  /// least kMinTrackTime [s] and travelled motion_min_travel at a mean speed no higher than
  /// motion_max_speed.
  static constexpr double kMinTrackTime = 0.5;

  /// Throws ParameterError if `params` is invalid.
  explicit MotionTracker(const ElevationMapParams& params);

  /// Follows the clusters of a cloud taken at `stamp` [s]. A stamp not after the previous one
  /// (time went back: a new episode, a bag looping) ends every track first.
  void update(const std::vector<BandCluster>& clusters, double stamp);

  const std::vector<MotionTrack>& tracks() const { return tracks_; }
  /// Track i's earlier footprints, merged (sorted, each column once).
  std::vector<ColumnKey> leftBy(std::size_t i) const;
  /// Marks track i a confirmed moving obstacle (MotionTrack::confirmed).
  void confirm(std::size_t i) { tracks_.at(i).confirmed = true; }
  /// Track i's earlier footprints less every column of the last update()'s clusters (sorted,
  /// each once), and forgets them: each column is released once.
  std::vector<ColumnKey> release(std::size_t i);
  /// The confirmed tracks the last update() followed.
  std::size_t confirmedTracks() const;
  /// The stamp of the last update() [s] (0 before the first).
  double lastStamp() const { return last_stamp_; }
  void clear();

 private:
  ElevationMapParams params_;
  std::vector<MotionTrack> tracks_;
  std::vector<ColumnKey> present_;  ///< every column of the last update()'s clusters
  int next_id_ = 0;
  double last_stamp_ = 0;
  bool started_ = false;
};

}  // namespace terp_costmap_layer
