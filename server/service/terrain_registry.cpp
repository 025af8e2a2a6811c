#include "service/terrain_registry.h"

namespace terralux::service {

void TerrainRegistry::add(std::unique_ptr<ServedTerrain> terrain) {
  const std::string name = terrain->name();
  terrains_[name] = std::move(terrain);
}

const ServedTerrain* TerrainRegistry::find(const std::string& name) const {
  auto it = terrains_.find(name);
  return it == terrains_.end() ? nullptr : it->second.get();
}

ServedTerrain* TerrainRegistry::find(const std::string& name) {
  auto it = terrains_.find(name);
  return it == terrains_.end() ? nullptr : it->second.get();
}

std::vector<const ServedTerrain*> TerrainRegistry::all() const {
  std::vector<const ServedTerrain*> out;
  for (const auto& [name, t] : terrains_) out.push_back(t.get());
  return out;
}

}  // namespace terralux::service
