#include "service/terrain_edits.h"

#include <chrono>
#include <mutex>

namespace terralux::service {

std::vector<TileRef> tilesTouching(const ServedTerrain& terrain, int level,
                                   const std::vector<std::uint8_t>& mask, int reach) {
  const LevelShape& s = terrain.shape(level);
  // A summed-area table of the mask answers each tile's grown window in four lookups.
  const std::size_t w1 = static_cast<std::size_t>(s.width) + 1;
  std::vector<std::uint32_t> sum(w1 * (s.height + 1));
  for (int r = 0; r < s.height; ++r)
    for (int c = 0; c < s.width; ++c)
      sum[(r + 1) * w1 + c + 1] = mask[static_cast<std::size_t>(r) * s.width + c] +
                                  sum[r * w1 + c + 1] + sum[(r + 1) * w1 + c] - sum[r * w1 + c];
  std::vector<TileRef> out;
  for (int y = 0; y < terrain.tilesY(level); ++y)
    for (int x = 0; x < terrain.tilesX(level); ++x) {
      const Window t = terrain.tileWindow(level, x, y);
      const std::size_t c0 = std::max(0, t.x0 - reach), r0 = std::max(0, t.y0 - reach);
      const std::size_t c1 = std::min(s.width, t.x0 + t.w + reach);
      const std::size_t r1 = std::min(s.height, t.y0 + t.h + reach);
      if (sum[r1 * w1 + c1] - sum[r0 * w1 + c1] - sum[r1 * w1 + c0] + sum[r0 * w1 + c0] > 0)
        out.push_back({level, x, y});
    }
  return out;
}

EditReport editTerrain(ServedTerrain& terrain, GeometryCache& cache, const HeightEdit& edit,
                       int reach) {
  const auto t0 = std::chrono::steady_clock::now();
  const HorizonOptions options = horizonOptionsFor(terrain);
  EditReport report;
  // Exclusive: no geometry of this terrain is being computed, or published, meanwhile.
  std::unique_lock lock(terrain.editMutex());
  const std::vector<SampleRect> dirty = terrain.applyEdit(edit);
  report.version = terrain.version();
  report.digest = terrain.editDigest();
  // Only sweep horizons can be brought up to date in place (updateGeometry); with another
  // method the terrain's geometry is dropped, to be computed again when asked for.
  // Nor a global raster's levels, whose horizons wrap at the antimeridian (updateGeometry
  // does not).
  const bool wraps = geo::wrapsEastWest(terrain.georef(), terrain.shape(0).width);
  const bool inPlace = cache.method().name() == "sweep" && !wraps;
  if (!inPlace) cache.dropTerrain(terrain.name());
  for (int level = 0; level < terrain.levels(); ++level) {
    if (dirty[level].empty()) continue;
    const Heightfield& after = terrain.heldLevel(level);
    std::vector<TileRef> tiles;
    if (const auto before = inPlace ? cache.cachedLevel(terrain.name(), level) : nullptr) {
      GeometryUpdate up = updateGeometry(*before, after, dirty[level], options, cache.executor());
      report.texelsRecomputed += up.horizonTexels;
      for (std::uint8_t c : up.changed) report.texelsChanged += c;
      tiles = tilesTouching(terrain, level, up.changed, reach);
      cache.replaceLevel(terrain.name(), level,
                         std::make_shared<const LightingGeometry>(std::move(up.geometry)),
                         report.version);
      ++report.exactLevels;
    } else {
      tiles = tilesTouching(terrain, level,
                            texelsSeeing(after, terrain.directions(), dirty[level],
                                         options.azimuth_offset), reach);
    }
    report.invalidated.insert(report.invalidated.end(), tiles.begin(), tiles.end());
  }
  // Adaptive tiles of this terrain have their own geometry, cut from the old heights.
  cache.clear(terrain.name(), /*tilesOnly=*/true);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace terralux::service
