// Terrains with their voids filled (LightingParameters.void_fill): for each terrain and fill,
// a copy of the terrain whose finest level is GDAL's fill of it (geo/void_fill.h) and whose
// coarser levels are halved from that, as if the DEM had been filled with gdal_fillnodata.py
// before it was served. Lighting, horizons and heights of the copy are the service's usual
// ones; its caches are its own (it has its own name and heights).
#pragma once

#include <cstdint>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "geo/void_fill.h"
#include "service/served_terrain.h"

namespace terralux::service {

class FilledTerrains {
 public:
  // At most this many fills kept per terrain (each a whole copy of its pyramid, and its own
  // lighting geometry in the cache); past it the one used longest ago is dropped.
  static constexpr int kFillsPerTerrain = 2;

  // The terrain with its voids filled by `fill`, at the terrain's version now; the terrain
  // itself where it has no voids. Built on first use (one caller builds, others wait) and
  // again after an edit. In-memory terrains only: InvalidInput for a windowed one.
  std::shared_ptr<const ServedTerrain> get(const ServedTerrain& terrain,
                                           const geo::VoidFill& fill);
  std::uint64_t builds() const;  // copies made so far
  // Drops the copies of a terrain, of every terrain when empty (ClearCache): the next
  // request builds them again.
  void forget(const std::string& terrain);

 private:
  struct Key {
    std::string terrain;
    geo::VoidFill fill;
    auto operator<=>(const Key&) const = default;
  };
  struct Entry {
    std::uint64_t version = 0;
    std::shared_future<std::shared_ptr<const ServedTerrain>> filled;
    std::uint64_t used = 0;  // the use count when last asked for: least recent first out
    std::uint64_t build = 0;  // which build made it (builds_ then)
  };
  mutable std::mutex mutex_;
  std::map<Key, Entry> entries_;  // guarded by mutex_
  std::uint64_t uses_ = 0;        // guarded by mutex_
  std::uint64_t builds_ = 0;      // guarded by mutex_
};

// The tile's void mask (LightmapTile.void_mask): one byte a sample of `w` at `level`, 1 where
// the terrain has a void; empty where it has none.
std::string voidMask(const ServedTerrain& terrain, int level, const Window& w);

}  // namespace terralux::service
