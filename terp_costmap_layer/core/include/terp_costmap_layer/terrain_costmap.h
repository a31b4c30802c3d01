// The whole TERP perception chain in one object (paper Sec. IV-A to IV-C):
// cloud -> ElevationMapper -> E -> E_N (Eq. 3), G, h (Eq. 4) -> A (Eq. 7) -> C (Eq. 11-12).
// The ROS layer, the standalone node and the Python simulator all drive this class.
#pragma once

#include <Eigen/Geometry>
#include <memory>

#include "terp_costmap_layer/attention_model.h"
#include "terp_costmap_layer/cost_map.h"
#include "terp_costmap_layer/elevation_mapper.h"
#include "terp_costmap_layer/params.h"
#include "terp_costmap_layer/terrain_memory.h"

namespace terp_costmap_layer {

/// Milliseconds spent per stage of one frame.
struct StageTimings {
  double filter_ms = 0;     ///< point checks + PCL voxel filter
  double insert_ms = 0;     ///< OctoMap updates + forgetting far regions
  double clear_ms = 0;      ///< clearing rays (see ElevationMapper)
  double extract_ms = 0;    ///< reading the max-elevation grid from the OctoMap
  double fill_ms = 0;       ///< nearest-neighbour fill of unobserved cells
  double features_ms = 0;   ///< E_N, G and h
  double attention_ms = 0;  ///< attention model forward pass
  double cost_ms = 0;       ///< C, scaling, lethal cells and costmap_2d values
  double memory_ms = 0;     ///< writing the frame into the memory
  double total() const {
    return filter_ms + insert_ms + clear_ms + extract_ms + fill_ms + features_ms + attention_ms +
           cost_ms + memory_ms;
  }
};

/// Everything one frame produces, on the robot-centred heading-aligned grid (grid.h).
struct TerrainFrame {
  ElevationMap elevation;            ///< E [m] and the observed mask
  Grid normalized_elevation;         ///< E_N [m]
  Grid gradient;                     ///< G [m/m]
  Eigen::VectorXf heading_gradient;  ///< h, n/2 values nearest first [m/m]
  Grid attention;                    ///< A
  CostMap cost;                      ///< C raw, scaled 0..100, lethal
  CostGrid costmap_values;           ///< costmap_2d encoding (0..252, 254, 255 only if configured)
  StageTimings timings;
};

/// `points_sensor` (float32, the sensor's frame, as a PointCloud2 carries them) in the world-fixed
/// frame: each point in double, `sensor_to_world` applied, rounded to float once. Non-finite
/// points stay non-finite (the mapper counts and drops them). The ROS node and the simulator both
/// bring their clouds into the world this way, so their maps agree bit for bit.
PointMatrix sensorToWorld(const Eigen::Ref<const PointMatrix>& points_sensor,
                          const Eigen::Isometry3d& sensor_to_world);

class TerrainCostmap {
 public:
  /// Validates `params` (throws ParameterError) and builds the model they name (throws
  /// ModelLoadError). A non-null `attention` replaces the model named in the parameters.
  explicit TerrainCostmap(const TerrainCostmapParams& params,
                          std::unique_ptr<AttentionModel> attention = nullptr);

  /// Inserts a cloud given in the world-fixed frame, observed at `pose`, seen from
  /// `sensor_origin` [m, world] if given (which enables clearing: ElevationMapper). Returns the
  /// filter statistics; timings of the filter, insert and clear stages go into the next frame's
  /// timings.
  /// `stamp` [s], when the cloud was taken, enables motion tracking (ElevationMapper): the
  /// columns a moving obstacle left are forgotten by the mapper, and by the memory at the next
  /// compute().
  InsertStats addCloud(const Eigen::Ref<const PointMatrix>& points_world, const RobotPose& pose,
                       const std::optional<Eigen::Vector3d>& sensor_origin = std::nullopt,
                       std::optional<double> stamp = std::nullopt);
  InsertStats addCloud(const pcl::PointCloud<pcl::PointXYZ>& cloud_world, const RobotPose& pose,
                       const std::optional<Eigen::Vector3d>& sensor_origin = std::nullopt,
                       std::optional<double> stamp = std::nullopt);
  /// A cloud in the sensor's frame whose pose in the world is `sensor_to_world`, observed with
  /// the robot at `pose`: sensorToWorld, then addCloud with clearing from the sensor's origin.
  InsertStats addSensorCloud(const Eigen::Ref<const PointMatrix>& points_sensor,
                             const Eigen::Isometry3d& sensor_to_world, const RobotPose& pose,
                             std::optional<double> stamp = std::nullopt);

  /// Computes a frame at `pose` from everything inserted so far, and writes it into the memory.
  TerrainFrame compute(const RobotPose& pose);

  /// E -> E_N, G, h, A, C for an elevation map computed elsewhere (tests, replay, training),
  /// written into the memory at the map's pose as compute()'s frames are.
  TerrainFrame computeFromElevation(ElevationMap elevation);

  const TerrainCostmapParams& params() const { return params_; }
  const ElevationMapper& mapper() const { return mapper_; }
  const AttentionModel& attentionModel() const { return *attention_; }
  /// The ground seen so far (TerrainMemory); null when memory_extent is 0.
  const TerrainMemory* memory() const { return memory_.get(); }
  /// Forgets the OctoMap and the memory.
  void clear() {
    mapper_.clear();
    pending_forgotten_.clear();
    if (memory_) memory_->clear();
  }

 private:
  InsertStats recordInsert(const InsertStats& stats);  ///< adds its timings to pending_

  TerrainCostmapParams params_;
  ElevationMapper mapper_;
  std::unique_ptr<AttentionModel> attention_;
  std::unique_ptr<TerrainMemory> memory_;
  StageTimings pending_;  ///< insert-side timings since the last compute()
  std::vector<Eigen::Vector2d> pending_forgotten_;  ///< columns forgotten since then
};

}  // namespace terp_costmap_layer
