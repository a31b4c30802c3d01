#include "terp_common/terrain_frame_registry.h"

#include <map>
#include <mutex>

namespace terp_common {

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, terp::TerrainFrameConstPtr> frames;
};

Registry& registry() {
  static Registry r;  // one per process: this library is loaded once
  return r;
}

}  // namespace

void TerrainFrameRegistry::publish(const std::string& name, terp::TerrainFrameConstPtr frame) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.frames[name] = std::move(frame);
}

terp::TerrainFrameConstPtr TerrainFrameRegistry::latest(const std::string& name) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  const auto it = r.frames.find(name);
  return it == r.frames.end() ? nullptr : it->second;
}

void TerrainFrameRegistry::withdraw(const std::string& name) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.frames.erase(name);
}

}  // namespace terp_common
