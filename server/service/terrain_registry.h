// The terrains a server serves, by name. Terrains may join while it serves (a slow one
// loads in the background), so it is safe to use from any thread; none ever leaves, so a
// pointer found stays valid for the registry's life.
#pragma once

#include <map>
#include <memory>
#include <set>
#include <shared_mutex>
#include <string>
#include <vector>

#include "service/served_terrain.h"

namespace terralux::service {

class TerrainRegistry {
 public:
  // Adds a terrain (it is no longer loading); std::invalid_argument for a name already served.
  void add(std::unique_ptr<ServedTerrain> terrain);
  const ServedTerrain* find(const std::string& name) const;
  ServedTerrain* find(const std::string& name);
  std::vector<const ServedTerrain*> all() const;

  // A terrain that is being loaded (requests for it are told to come back), and the end of
  // a load that failed.
  void loading(const std::string& name);
  void failed(const std::string& name);
  bool isLoading(const std::string& name) const;

 private:
  mutable std::shared_mutex mutex_;
  std::map<std::string, std::unique_ptr<ServedTerrain>> terrains_;  // guarded by mutex_
  std::set<std::string> loading_;                                   // guarded by mutex_
};

}  // namespace terralux::service
