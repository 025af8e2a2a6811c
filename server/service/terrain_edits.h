// Terrain edits as the service applies them: the heights changed, every cached level's
// geometry brought up to date by recomputing only what can see the edit, and the tiles whose
// lightmaps changed, for the reply and for watchers.
#pragma once

#include <cstdint>
#include <vector>

#include "service/geometry_cache.h"

namespace terralux::service {

struct EditReport {
  std::uint64_t version = 0, digest = 0;
  std::vector<TileRef> invalidated;  // sorted by level, then row, then column
  std::size_t texelsRecomputed = 0;  // texel-directions whose horizons were recomputed
  std::size_t texelsChanged = 0;     // texels whose geometry changed (cached levels)
  int exactLevels = 0;               // levels whose tiles come from the changed texels
  double seconds = 0;
};

// Applies `edit` (level-0 samples) to an in-memory terrain. Levels whose geometry is cached
// are updated in the cache (sweep horizons; with another method the terrain's entries are
// dropped instead, and every level counts as uncached), and their invalidated tiles are those with a changed texel within
// `reach` texels (the interreflection window's half-width, which lightmaps read); the other
// levels, having nothing to compare with, invalidate every tile that can see the edit.
// Throws InvalidInput for a bad edit or a windowed terrain.
EditReport editTerrain(ServedTerrain& terrain, GeometryCache& cache, const HeightEdit& edit,
                       int reach);

// The tiles of a level with a marked texel within `reach` texels of their samples.
std::vector<TileRef> tilesTouching(const ServedTerrain& terrain, int level,
                                   const std::vector<std::uint8_t>& mask, int reach);

}  // namespace terralux::service
