#include "terp_common/terrain_frame_registry.h"

#include <map>
#include <memory>
#include <mutex>

namespace terp_common {

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, terp::TerrainFrameConstPtr> frames;
  // shared_ptr: a reader asked for a window stays alive while a layer withdraws it
  std::map<std::string, std::shared_ptr<const TerrainMemoryRegistry::Reader>> memories;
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

void TerrainMemoryRegistry::lend(const std::string& name, Reader reader) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.memories[name] = std::make_shared<const Reader>(std::move(reader));
}

std::optional<MemoryWindow> TerrainMemoryRegistry::window(const std::string& name,
                                                          const Eigen::AlignedBox2d& box) {
  std::shared_ptr<const Reader> reader;
  {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    const auto it = r.memories.find(name);
    if (it == r.memories.end()) return std::nullopt;
    reader = it->second;
  }
  return (*reader)(box);
}

bool TerrainMemoryRegistry::lent(const std::string& name) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  return r.memories.count(name) > 0;
}

void TerrainMemoryRegistry::withdraw(const std::string& name) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.memories.erase(name);
}

}  // namespace terp_common
