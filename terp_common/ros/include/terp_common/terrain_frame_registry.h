// Inside move_base the TERP layer and the TERP planner share one process: the layer hands its
// newest terp/TerrainFrame to the planner here, by the layer's name, instead of through a topic.
// The planner then reads it with fromTerrainFrame(), as the standalone planner node reads the
// cost-map node's message, so both plan on what the benchmark plans on. A shared library
// (terp_frame_registry) holds the one registry of the process, whichever plugin loads first.
#pragma once

#include <string>

#include <terp/TerrainFrame.h>  // generated from msg/TerrainFrame.msg

namespace terp_common {

/// The newest frame of each named source in this process; thread-safe.
class TerrainFrameRegistry {
 public:
  /// Replaces `name`'s frame (a costmap layer: its namespace, e.g. /move_base/local_costmap/
  /// terp_terrain).
  static void publish(const std::string& name, terp::TerrainFrameConstPtr frame);
  /// `name`'s newest frame, or null when it has published none (or withdrew).
  static terp::TerrainFrameConstPtr latest(const std::string& name);
  /// Withdraws `name`'s frame (a layer that is reset or destroyed).
  static void withdraw(const std::string& name);
};

}  // namespace terp_common
