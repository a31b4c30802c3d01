#include "terp_costmap_layer/terp_costmap_layer.h"

#include <costmap_2d/cost_values.h>
#include <pluginlib/class_list_macros.hpp>

#include <algorithm>
#include <boost/make_shared.hpp>

#include "terp_common/terrain_frame_registry.h"

PLUGINLIB_EXPORT_CLASS(terp_costmap_layer::TerpCostmapLayer, costmap_2d::Layer)

namespace terp_costmap_layer {

static_assert(costmap_values::kLethal == costmap_2d::LETHAL_OBSTACLE &&
                  costmap_values::kNoInformation == costmap_2d::NO_INFORMATION &&
                  costmap_values::kInscribed == costmap_2d::INSCRIBED_INFLATED_OBSTACLE,
              "the core's restated costmap_2d values must match costmap_2d's");

void TerpCostmapLayer::onInitialize() {
  ros::NodeHandle nh("~/" + name_);
  // The costmap's own frames are the defaults, so a layer needs no frame parameters.
  if (!nh.hasParam("global_frame")) {
    nh.setParam("global_frame", layered_costmap_->getGlobalFrameID());
  }
  // The layer is "<costmap>/<layer>": the costmap's own parameters sit one level up.
  const std::string costmap_ns =
      name_.substr(0, name_.rfind('/') == std::string::npos ? 0 : name_.rfind('/'));
  std::string robot_frame;
  if (!nh.hasParam("robot_frame") &&
      ros::NodeHandle("~/" + costmap_ns).getParam("robot_base_frame", robot_frame)) {
    nh.setParam("robot_frame", robot_frame);
  }
  nh.param("enabled", enabled_, true);
  std::string method;
  nh.param<std::string>("combination_method", method, "max");
  if (method != "max" && method != "overwrite") {
    throw ParameterError("parameter 'combination_method' must be \"max\" or \"overwrite\", got \"" +
                         method + "\"");
  }
  overwrite_ = method == "overwrite";
  std::string mode;
  nh.param<std::string>("mode", mode, "window");
  if (mode != "window" && mode != "memory") {
    throw ParameterError("parameter 'mode' must be \"window\" or \"memory\", got \"" + mode + "\"");
  }
  memory_mode_ = mode == "memory";
  registry_name_ = nh.getNamespace();
  terp_ = std::make_shared<TerrainCostmapROS>(
      nh, *tf_, std::set<std::string>{"enabled", "combination_method", "mode"});
  if (memory_mode_ && terp_->coreParams().memory.memory_extent <= 0) {
    throw ParameterError("parameter 'mode' is \"memory\" but memory_extent is 0 (no memory)");
  }
  lendMemory();
  current_ = true;
  default_value_ = costmap_2d::NO_INFORMATION;
  matchSize();
}

void TerpCostmapLayer::lendMemory() {
  // The TERP global planner plans the route over this (docs/ros.md): the memory itself, in
  // float cost with E and the observed mask, not the master grid's bytes.
  if (!memory_mode_) return;
  // The reader holds the pipeline weakly: once the layer is gone it reads nothing, and a read
  // under way finishes on the pipeline it locked.
  const std::weak_ptr<TerrainCostmapROS> weak = terp_;
  terp_common::TerrainMemoryRegistry::lend(
      registry_name_, [weak](const Eigen::AlignedBox2d& box) -> std::optional<MemoryWindow> {
        const std::shared_ptr<TerrainCostmapROS> terp = weak.lock();
        if (!terp) return std::nullopt;
        return terp->memoryWindow(box);
      });
}

void TerpCostmapLayer::clearLastWindow() {
  if (!has_last_) return;
  // The window is kept in world coordinates: a rolling costmap may have moved its origin since.
  int x0, y0, x1, y1;
  worldToMapEnforceBounds(last_min_wx_ + 0.5 * resolution_, last_min_wy_ + 0.5 * resolution_, x0,
                          y0);
  worldToMapEnforceBounds(last_max_wx_ - 0.5 * resolution_, last_max_wy_ - 0.5 * resolution_, x1,
                          y1);
  for (int y = y0; y <= y1; ++y) {
    std::fill(costmap_ + y * size_x_ + x0, costmap_ + y * size_x_ + x1 + 1,
              costmap_2d::NO_INFORMATION);
  }
}

void TerpCostmapLayer::updateBounds(double robot_x, double robot_y, double, double* min_x,
                                    double* min_y, double* max_x, double* max_y) {
  if (!enabled_) return;
  // costmap_2d moves only the master's origin in a rolling window: each layer moves its own.
  if (layered_costmap_->isRolling()) {
    updateOrigin(robot_x - getSizeInMetersX() / 2, robot_y - getSizeInMetersY() / 2);
  }
  std::string why;
  const auto frame = terp_->update(why);
  if (!frame) {
    current_ = false;
    ROS_WARN_THROTTLE(5.0, "%s: no TERP cost-map: %s", name_.c_str(), why.c_str());
    return;
  }
  current_ = true;
  terp_common::TerrainFrameRegistry::publish(
      registry_name_, boost::make_shared<terp::TerrainFrame>(toTerrainFrameMsg(
                          *frame, layered_costmap_->getGlobalFrameID(), terp_->lastCloudStamp())));
  if (memory_mode_) {
    const Eigen::AlignedBox2d written = writeMemory();
    if (!written.isEmpty()) {
      touch(written.min().x(), written.min().y(), min_x, min_y, max_x, max_y);
      touch(written.max().x(), written.max().y(), min_x, min_y, max_x, max_y);
    }
    return;
  }
  const WorldCostWindow w =
      resampleToWorld(frame->costmap_values, frame->elevation.geometry, frame->elevation.pose,
                      origin_x_, origin_y_, resolution_);
  const auto touchLastWindow = [&] {
    touch(last_min_wx_, last_min_wy_, min_x, min_y, max_x, max_y);
    touch(last_max_wx_, last_max_wy_, min_x, min_y, max_x, max_y);
  };
  // Forget the previous window, and report it as touched so the master forgets it too.
  clearLastWindow();
  if (has_last_) touchLastWindow();
  const int sx = static_cast<int>(size_x_), sy = static_cast<int>(size_y_);
  const int x0 = std::clamp(w.min_ix, 0, sx), x1 = std::clamp(w.max_ix, 0, sx);
  const int y0 = std::clamp(w.min_iy, 0, sy), y1 = std::clamp(w.max_iy, 0, sy);
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      costmap_[y * size_x_ + x] = w.data[(y - w.min_iy) * w.size_x + (x - w.min_ix)];
    }
  }
  has_last_ = x1 > x0 && y1 > y0;
  if (!has_last_) return;
  last_min_wx_ = origin_x_ + x0 * resolution_, last_min_wy_ = origin_y_ + y0 * resolution_;
  last_max_wx_ = origin_x_ + x1 * resolution_, last_max_wy_ = origin_y_ + y1 * resolution_;
  touchLastWindow();
}

Eigen::AlignedBox2d TerpCostmapLayer::writeMemory() {
  // The whole grid: a rolling window brings in cells the memory may hold from before.
  const Eigen::AlignedBox2d box(
      Eigen::Vector2d(origin_x_, origin_y_),
      Eigen::Vector2d(origin_x_ + getSizeInMetersX(), origin_y_ + getSizeInMetersY()));
  const auto w = terp_->memoryWindow(box);
  if (!w || w->rows() == 0 || w->cols() == 0) return Eigen::AlignedBox2d();
  // The memory's cost and lethal cells in costmap_2d values, by the frames' own encoding.
  const CostMap cost{w->cost, w->cost, w->lethal};
  const CostGrid values = toCostmapValues(cost, w->observed, terp_->coreParams().cost);
  const int sx = static_cast<int>(size_x_), sy = static_cast<int>(size_y_);
  for (int y = 0; y < sy; ++y) {
    for (int x = 0; x < sx; ++x) {
      const Cell c = w->mapping.cellOf(Eigen::Vector2d(origin_x_ + (x + 0.5) * resolution_,
                                                       origin_y_ + (y + 0.5) * resolution_));
      if (c.row < 0 || c.row >= w->rows() || c.col < 0 || c.col >= w->cols()) continue;
      costmap_[y * size_x_ + x] =
          w->observed(c.row, c.col) ? values(c.row, c.col) : costmap_2d::NO_INFORMATION;
    }
  }
  return box;
}

void TerpCostmapLayer::updateCosts(costmap_2d::Costmap2D& master, int min_i, int min_j, int max_i,
                                   int max_j) {
  if (!enabled_) return;
  if (overwrite_) {
    updateWithOverwrite(master, min_i, min_j, max_i, max_j);
  } else {
    updateWithMax(master, min_i, min_j, max_i, max_j);
  }
}

void TerpCostmapLayer::reset() {
  terp_common::TerrainFrameRegistry::withdraw(registry_name_);
  terp_->reset();
  resetMaps();
  has_last_ = false;
  current_ = true;
}

void TerpCostmapLayer::activate() {
  reset();
  lendMemory();
}

void TerpCostmapLayer::deactivate() {
  terp_common::TerrainFrameRegistry::withdraw(registry_name_);
  terp_common::TerrainMemoryRegistry::withdraw(registry_name_);
  has_last_ = false;
}

TerpCostmapLayer::~TerpCostmapLayer() {
  if (registry_name_.empty()) return;
  terp_common::TerrainFrameRegistry::withdraw(registry_name_);
  terp_common::TerrainMemoryRegistry::withdraw(registry_name_);
}

}  // namespace terp_costmap_layer
