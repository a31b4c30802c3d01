// TerpCostmapLayer: TERP's attention-weighted terrain cost-map as a costmap_2d layer.
//
// Subscribes a PointCloud2 (TerrainCostmapROS: tf2 into the costmap's global frame, the core's
// OctoMap, E_N, A, C); updateBounds computes a frame at the robot's pose, writes it into the
// layer's own grid and marks the union of this and the previous frame's window; updateCosts
// combines the layer into the master grid with `combination_method`: "max" (updateWithMax) or
// "overwrite" (updateWithOverwrite: every cell TERP observed replaces the master's). Parameters:
// those of TerrainCostmapROS under the layer's namespace, plus `enabled` and
// `combination_method`. Each frame also goes, whole, to the TERP planner in the same process
// (terp_common::TerrainFrameRegistry, under the layer's namespace, e.g.
// /move_base/local_costmap/terp_terrain): the planner plans on its float cost and E, as the
// benchmark does, not on the master grid's bytes. `mode` "memory" (for a global costmap) writes
// the core's memory of the ground seen (TerrainMemory) instead of the newest frame: each update
// rewrites the layer's grid from the memory, so a dead end stays in the global costmap after the
// robot has left it, and move_base's global planner plans round it; ground never seen stays
// NO_INFORMATION. "window" (the default) writes the newest frame only and forgets the last one.
// Built only where costmap_2d is found.
#pragma once

#include <costmap_2d/costmap_layer.h>

#include <memory>
#include <string>

#include "terp_costmap_layer/terrain_costmap_ros.h"

namespace terp_costmap_layer {

class TerpCostmapLayer : public costmap_2d::CostmapLayer {
 public:
  void onInitialize() override;
  void updateBounds(double robot_x, double robot_y, double robot_yaw, double* min_x, double* min_y,
                    double* max_x, double* max_y) override;
  void updateCosts(costmap_2d::Costmap2D& master, int min_i, int min_j, int max_i,
                   int max_j) override;
  void reset() override;
  void activate() override;
  void deactivate() override;
  ~TerpCostmapLayer() override;

 private:
  /// Writes 255 over the cells of the last frame's window (before a new frame replaces it).
  void clearLastWindow();
  void lendMemory();  ///< in memory mode: to the TERP global planner, by registry_name_

  /// Memory mode: the memory's cells over the layer's whole grid (NO_INFORMATION where never
  /// observed); returns the world box written [m] (empty when nothing was).
  Eigen::AlignedBox2d writeMemory();

  // Shared with the memory reader lent to the registry (lendMemory()): a window being read on
  // the planner's thread keeps the pipeline alive while the layer is destroyed.
  std::shared_ptr<TerrainCostmapROS> terp_;
  bool overwrite_ = false;
  bool memory_mode_ = false;
  std::string registry_name_;  ///< the layer's namespace: its frames' name for the planner
  // The last window written, in world coordinates [m] of the global frame, if there is one.
  double last_min_wx_ = 0, last_min_wy_ = 0, last_max_wx_ = 0, last_max_wy_ = 0;
  bool has_last_ = false;
};

}  // namespace terp_costmap_layer
