// The terrains a server serves, by name.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "service/served_terrain.h"

namespace terralux::service {

class TerrainRegistry {
 public:
  void add(std::unique_ptr<ServedTerrain> terrain);
  const ServedTerrain* find(const std::string& name) const;
  ServedTerrain* find(const std::string& name);
  std::vector<const ServedTerrain*> all() const;

 private:
  std::map<std::string, std::unique_ptr<ServedTerrain>> terrains_;
};

}  // namespace terralux::service
