#include "service/terrain_registry.h"

#include <mutex>
#include <stdexcept>

namespace terralux::service {

void TerrainRegistry::add(std::unique_ptr<ServedTerrain> terrain) {
  const std::string name = terrain->name();
  std::unique_lock lock(mutex_);
  // Never replaced: callers hold plain pointers to the terrains they serve.
  if (terrains_.count(name))
    throw std::invalid_argument("a terrain named '" + name + "' is already served");
  terrains_[name] = std::move(terrain);
  loading_.erase(name);
}

const ServedTerrain* TerrainRegistry::find(const std::string& name) const {
  std::shared_lock lock(mutex_);
  auto it = terrains_.find(name);
  return it == terrains_.end() ? nullptr : it->second.get();
}

ServedTerrain* TerrainRegistry::find(const std::string& name) {
  std::shared_lock lock(mutex_);
  auto it = terrains_.find(name);
  return it == terrains_.end() ? nullptr : it->second.get();
}

std::vector<const ServedTerrain*> TerrainRegistry::all() const {
  std::shared_lock lock(mutex_);
  std::vector<const ServedTerrain*> out;
  for (const auto& [name, t] : terrains_) out.push_back(t.get());
  return out;
}

void TerrainRegistry::loading(const std::string& name) {
  std::unique_lock lock(mutex_);
  loading_.insert(name);
}

void TerrainRegistry::failed(const std::string& name) {
  std::unique_lock lock(mutex_);
  loading_.erase(name);
}

bool TerrainRegistry::isLoading(const std::string& name) const {
  std::shared_lock lock(mutex_);
  return loading_.count(name) > 0;
}

}  // namespace terralux::service
