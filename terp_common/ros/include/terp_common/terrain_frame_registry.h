// Inside move_base the TERP layer and the TERP planner share one process: the layer hands its
// newest terp/TerrainFrame to the planner here, by the layer's name, instead of through a topic.
// The planner then reads it with fromTerrainFrame(), as the standalone planner node reads the
// cost-map node's message, so both plan on what the benchmark plans on. A shared library
// (terp_frame_registry) holds the one registry of the process, whichever plugin loads first.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string>

#include <terp/TerrainFrame.h>  // generated from msg/TerrainFrame.msg

#include "terp_common/memory_window.h"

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

/// The same for a layer's memory of the ground (the layer's `mode: memory`): a layer lends a
/// reader of its memory, which the TERP global planner asks for the window it plans the route
/// over, as the benchmark's route setting reads the cost-map core's memory. Thread-safe; the
/// reader is called under no lock of this registry's, so it must guard its own data.
class TerrainMemoryRegistry {
 public:
  /// The window of `box` [m, the costmap's global frame], or nullopt when the memory holds none.
  using Reader = std::function<std::optional<MemoryWindow>(const Eigen::AlignedBox2d& box)>;
  /// Replaces `name`'s reader (named as in TerrainFrameRegistry).
  static void lend(const std::string& name, Reader reader);
  /// `name`'s window of `box`; nullopt when no reader is lent under `name` or it has none.
  static std::optional<MemoryWindow> window(const std::string& name,
                                            const Eigen::AlignedBox2d& box);
  /// Whether a reader is lent under `name`.
  static bool lent(const std::string& name);
  /// Takes `name`'s reader back (a layer that is deactivated or destroyed).
  static void withdraw(const std::string& name);
};

}  // namespace terp_common
