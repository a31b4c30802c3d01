#include "terp_costmap_layer/terrain_costmap.h"

#include <chrono>
#include <cmath>

#include "terp_costmap_layer/terrain_features.h"

namespace terp_costmap_layer {

namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

const TerrainCostmapParams& validated(const TerrainCostmapParams& params) {
  params.validate();
  return params;
}

}  // namespace

PointMatrix sensorToWorld(const Eigen::Ref<const PointMatrix>& points_sensor,
                          const Eigen::Isometry3d& sensor_to_world) {
  PointMatrix out(points_sensor.rows(), 3);
  for (Eigen::Index i = 0; i < points_sensor.rows(); ++i) {
    const Eigen::Vector3d p = points_sensor.row(i).transpose().cast<double>();
    if (p.allFinite()) {
      out.row(i) = (sensor_to_world * p).cast<float>().transpose();
    } else {
      out.row(i) = points_sensor.row(i);
    }
  }
  return out;
}

TerrainCostmap::TerrainCostmap(const TerrainCostmapParams& params,
                               std::unique_ptr<AttentionModel> attention)
    : params_(validated(params)),
      mapper_(params_.elevation),
      attention_(attention ? std::move(attention)
                           : makeAttentionModel(params_.attention, params_.elevation.grid_size)),
      memory_(params_.memory.memory_extent > 0
                  ? std::make_unique<TerrainMemory>(params_.elevation.resolution,
                                                    params_.memory.memory_extent)
                  : nullptr) {}

InsertStats TerrainCostmap::addCloud(const Eigen::Ref<const PointMatrix>& points_world,
                                     const RobotPose& pose,
                                     const std::optional<Eigen::Vector3d>& sensor_origin,
                                     std::optional<double> stamp) {
  return recordInsert(mapper_.insertCloud(points_world, pose, sensor_origin, stamp));
}

InsertStats TerrainCostmap::addCloud(const pcl::PointCloud<pcl::PointXYZ>& cloud_world,
                                     const RobotPose& pose,
                                     const std::optional<Eigen::Vector3d>& sensor_origin,
                                     std::optional<double> stamp) {
  return recordInsert(mapper_.insertCloud(cloud_world, pose, sensor_origin, stamp));
}

InsertStats TerrainCostmap::addSensorCloud(const Eigen::Ref<const PointMatrix>& points_sensor,
                                           const Eigen::Isometry3d& sensor_to_world,
                                           const RobotPose& pose, std::optional<double> stamp) {
  return addCloud(sensorToWorld(points_sensor, sensor_to_world), pose,
                  Eigen::Vector3d(sensor_to_world.translation()), stamp);
}

InsertStats TerrainCostmap::recordInsert(const InsertStats& stats) {
  pending_.filter_ms += stats.filter_ms;
  pending_.insert_ms += stats.insert_ms;
  pending_.clear_ms += stats.clear_ms;
  const std::vector<Eigen::Vector2d>& gone = mapper_.forgottenColumns();
  pending_forgotten_.insert(pending_forgotten_.end(), gone.begin(), gone.end());
  return stats;
}

TerrainFrame TerrainCostmap::compute(const RobotPose& pose) {
  // Before the frame is written into it: where a moving obstacle stood, and the two cells around
  // that the step rule marks lethal beside a step (stepCells()).
  if (memory_) memory_->forget(pending_forgotten_, 2);
  pending_forgotten_.clear();
  TerrainFrame frame = computeFromElevation(mapper_.extract(pose));
  frame.timings.filter_ms = pending_.filter_ms;
  frame.timings.insert_ms = pending_.insert_ms;
  frame.timings.clear_ms = pending_.clear_ms;
  pending_ = StageTimings{};
  return frame;
}

TerrainFrame TerrainCostmap::computeFromElevation(ElevationMap elevation) {
  const int n = params_.elevation.grid_size;
  if (elevation.elevation.rows() != n || elevation.elevation.cols() != n ||
      elevation.observed.rows() != n || elevation.observed.cols() != n) {
    throw std::invalid_argument("TerrainCostmap: elevation map is not " + std::to_string(n) +
                                " x " + std::to_string(n));
  }
  const Grid& span = elevation.column_span;
  if (span.size() != 0 && (span.rows() != n || span.cols() != n)) {
    throw std::invalid_argument("TerrainCostmap: column spans are not " + std::to_string(n) +
                                " x " + std::to_string(n) + " (nor empty)");
  }
  TerrainFrame frame;
  frame.timings.extract_ms = elevation.extract_ms;
  frame.timings.fill_ms = elevation.fill_ms;
  frame.elevation = std::move(elevation);

  auto start = std::chrono::steady_clock::now();
  const Grid& e = frame.elevation.elevation;
  frame.normalized_elevation = normalizedElevation(e, params_.cost.ground_clearance);
  frame.gradient = elevationGradient(e, params_.elevation.resolution);
  frame.heading_gradient = headingGradientVector(frame.gradient);
  frame.timings.features_ms = msSince(start);

  start = std::chrono::steady_clock::now();
  frame.attention = attention_->compute(frame.normalized_elevation);
  frame.timings.attention_ms = msSince(start);

  start = std::chrono::steady_clock::now();
  frame.cost =
      computeCostMap(frame.normalized_elevation, frame.gradient, frame.attention, params_.cost);
  if (params_.cost.max_step > 0) {
    // An OctoMap cell's height is the highest of its columns' points, and a column's highest
    // point may lie anywhere along its diagonal: on a slope that moves the height by up to the
    // diagonal times the slope, which the step rule allows for. Heights handed in (no column
    // spans: sampled off a known surface) are taken as exact.
    const bool from_octomap = frame.elevation.column_span.size() != 0;
    const double slope_reach =
        from_octomap ? std::sqrt(2.0) * params_.elevation.octree_resolution : 0.0;
    frame.cost.lethal =
        frame.cost.lethal.array() || stepCells(e, frame.elevation.observed, params_.cost.max_step,
                                               slope_reach, params_.elevation.resolution)
                                         .array();
  }
  if (params_.cost.max_face > 0) {
    frame.cost.lethal = frame.cost.lethal.array() ||
                        faceCells(frame.elevation.column_span, frame.gradient,
                                  params_.elevation.octree_resolution, params_.cost.max_face)
                            .array();
  }
  if (params_.cost.unobserved_max_cost < 100.0) {
    const MaskGrid& observed = frame.elevation.observed;
    const auto cap = static_cast<float>(params_.cost.unobserved_max_cost);
    frame.cost.scaled = observed.select(frame.cost.scaled, frame.cost.scaled.cwiseMin(cap));
    frame.cost.lethal =
        frame.cost.lethal.array() &&
        (observed.array() || frame.cost.scaled.array() > static_cast<float>(params_.cost.c_max));
  }
  frame.costmap_values = toCostmapValues(frame.cost, frame.elevation.observed, params_.cost);
  frame.timings.cost_ms = msSince(start);

  if (memory_) {
    start = std::chrono::steady_clock::now();
    const RobotPose& at = frame.elevation.pose;
    memory_->update(frame.elevation.geometry.placedAt(at.x, at.y, at.yaw), e,
                    frame.elevation.reference_z, frame.cost.scaled, frame.cost.lethal,
                    frame.elevation.observed, {at.x, at.y});
    frame.timings.memory_ms = msSince(start);
  }
  return frame;
}

}  // namespace terp_costmap_layer
