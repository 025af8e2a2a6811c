#include "service/filled_terrains.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <shared_mutex>
#include <vector>

#include "engine/errors.h"

namespace terralux::service {

namespace {

// Unique per build: a copy's cache entries are never taken for another fill or version.
std::string filledName(const ServedTerrain& t, const geo::VoidFill& f, std::uint64_t build) {
  char fill[96];
  std::snprintf(fill, sizeof fill, "within %.17g samples, %d smoothing", f.max_distance,
                f.smoothing_iterations);
  return t.name() + " (voids filled " + fill + ", build " + std::to_string(build) + ")";
}

// Level 0's heights with NaN at its voids, filled; null where it has no voids. The copy is
// labelled with the version its heights are of, read with them.
std::shared_ptr<const ServedTerrain> buildFilled(const ServedTerrain& t, const geo::VoidFill& f,
                                                 std::uint64_t build) {
  std::vector<float> heights;
  int width = 0, height = 0;
  std::uint64_t version = 0, digest = 0;
  {
    std::shared_lock lock(t.editMutex());
    const Heightfield& base = t.heldLevel(0);
    if (!base.hasVoids()) return nullptr;
    width = base.width();
    height = base.height();
    heights.assign(base.heights().begin(), base.heights().end());
    for (std::size_t i = 0; i < heights.size(); ++i)
      if (base.voidMask()[i]) heights[i] = std::numeric_limits<float>::quiet_NaN();
    version = t.version();
    digest = t.editDigest();
  }
  geo::fillVoids(heights, width, height, f);
  return t.withHeights(filledName(t, f, build), std::move(heights), version, digest);
}

}  // namespace

std::shared_ptr<const ServedTerrain> FilledTerrains::get(const ServedTerrain& terrain,
                                                         const geo::VoidFill& fill) {
  if (terrain.windowed())
    throw InvalidInput("void_fill is served for terrains held in memory; '" + terrain.name() +
                       "' is windowed (fill its raster with gdal_fillnodata.py instead)");
  geo::validate(fill);
  const auto itself = [&] {  // an aliasing pointer that owns nothing
    return std::shared_ptr<const ServedTerrain>(std::shared_ptr<const ServedTerrain>{}, &terrain);
  };
  std::promise<std::shared_ptr<const ServedTerrain>> mine;
  std::shared_future<std::shared_ptr<const ServedTerrain>> filled;
  const Key key{terrain.name(), fill};
  std::uint64_t build = 0;
  {
    std::lock_guard lock(mutex_);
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
      build = ++builds_;
      it->second = {terrain.version(), mine.get_future().share(), ++uses_, build};
    }
  }
  if (filled.valid()) {
    auto t = filled.get();  // rethrows what the builder threw
    return t ? t : itself();
  }
  try {
    auto t = buildFilled(terrain, fill, build);
    mine.set_value(t);
    return t ? t : itself();  // no voids: the terrain itself, not owned
  } catch (...) {
    mine.set_exception(std::current_exception());
    std::lock_guard lock(mutex_);
    // The next caller tries again; an entry made since by another build stays.
    const auto it = entries_.find(key);
    if (it != entries_.end() && it->second.build == build) entries_.erase(it);
    throw;
  }
}

void FilledTerrains::forget(const std::string& terrain) {
  std::lock_guard lock(mutex_);
  std::erase_if(entries_,
                [&](const auto& e) { return terrain.empty() || e.first.terrain == terrain; });
}

std::uint64_t FilledTerrains::builds() const {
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
