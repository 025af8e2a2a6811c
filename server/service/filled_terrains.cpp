#include "service/filled_terrains.h"

#include <cmath>
#include <limits>
#include <shared_mutex>
#include <vector>

#include "engine/errors.h"

namespace terralux::service {

namespace {

std::string filledName(const ServedTerrain& t, const geo::VoidFill& f) {
  return t.name() + " (voids filled within " + std::to_string(f.max_distance) + " samples, " +
         std::to_string(f.smoothing_iterations) + " smoothing, version " +
         std::to_string(t.version()) + ")";
}

// Level 0's heights with NaN at its voids, filled; null where it has no voids.
std::shared_ptr<const ServedTerrain> build(const ServedTerrain& t, const geo::VoidFill& f) {
  std::vector<float> heights;
  int width = 0, height = 0;
  std::string name;
  {
    std::shared_lock lock(t.editMutex());
    const Heightfield& base = t.heldLevel(0);
    if (!base.hasVoids()) return nullptr;
    width = base.width();
    height = base.height();
    heights.assign(base.heights().begin(), base.heights().end());
    for (std::size_t i = 0; i < heights.size(); ++i)
      if (base.voidMask()[i]) heights[i] = std::numeric_limits<float>::quiet_NaN();
    name = filledName(t, f);
  }
  geo::fillVoids(heights, width, height, f);
  return t.withHeights(std::move(name), std::move(heights));
}

}  // namespace

std::shared_ptr<const ServedTerrain> FilledTerrains::get(const ServedTerrain& terrain,
                                                         const geo::VoidFill& fill) {
  if (terrain.windowed())
    throw InvalidInput("void_fill is served for terrains held in memory; '" + terrain.name() +
                       "' is windowed (fill its raster with gdal_fillnodata.py instead)");
  geo::validate(fill);
  std::promise<std::shared_ptr<const ServedTerrain>> mine;
  std::shared_future<std::shared_ptr<const ServedTerrain>> filled;
  {
    std::lock_guard lock(mutex_);
    const Key key{terrain.name(), fill};
    auto it = entries_.find(key);
    if (it != entries_.end() && it->second.version == terrain.version()) {
      it->second.used = ++uses_;
      filled = it->second.filled;
    } else {
      if (it == entries_.end()) {
        int kept = 0;
        auto oldest = entries_.end();
        for (auto e = entries_.begin(); e != entries_.end(); ++e)
          if (e->first.terrain == terrain.name()) {
            ++kept;
            if (oldest == entries_.end() || e->second.used < oldest->second.used) oldest = e;
          }
        if (kept >= kFillsPerTerrain) entries_.erase(oldest);
        it = entries_.emplace(key, Entry{}).first;
      }
      it->second = {terrain.version(), mine.get_future().share(), ++uses_};
      ++builds_;
    }
  }
  if (filled.valid()) {
    auto t = filled.get();  // rethrows what the builder threw
    return t ? t : std::shared_ptr<const ServedTerrain>(std::shared_ptr<const ServedTerrain>{},
                                                        &terrain);
  }
  try {
    auto t = build(terrain, fill);
    mine.set_value(t);
    if (t) return t;
    return {std::shared_ptr<const ServedTerrain>{}, &terrain};  // no voids: itself, not owned
  } catch (...) {
    mine.set_exception(std::current_exception());
    std::lock_guard lock(mutex_);
    entries_.erase(Key{terrain.name(), fill});  // the next caller tries again
    throw;
  }
}

int FilledTerrains::builds() const {
  std::lock_guard lock(mutex_);
  return builds_;
}

std::string voidMask(const ServedTerrain& terrain, int level, const Window& w) {
  const Heightfield f = terrain.heights(level, w);
  if (!f.hasVoids()) return {};
  std::string mask(f.size(), '\0');
  for (std::size_t i = 0; i < f.size(); ++i) mask[i] = f.voidMask()[i] ? 1 : 0;
  return mask;
}

}  // namespace terralux::service
