// The lighting geometry of a tile: what is computed for it (the horizon work its plan
// chose), over which region (the tile and a margin), and from which surroundings (a near
// window and the far field), from the terrain alone. The geometry cache decides when.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <utility>
#include <variant>

#include "engine/adaptive.h"
#include "engine/executor.h"
#include "engine/horizon.h"
#include "engine/lighting_geometry.h"
#include "service/served_terrain.h"
#include "service/shared_horizons.h"

namespace terralux::service {

// What horizons a geometry is computed with: the terrain's own directions; a count a tile's
// plan chose (adaptive quality), with or without the far field; or none, for a flat tile
// that nothing rises above (each texel's horizon its own tangent plane).
struct TerrainDirections {
  auto operator<=>(const TerrainDirections&) const = default;
};
struct PlannedDirections {
  int count = 16;
  bool far_field = true;  // false (windowed terrains): the near window alone
  auto operator<=>(const PlannedDirections&) const = default;
};
struct FlatTile {
  auto operator<=>(const FlatTile&) const = default;
};
using HorizonWork = std::variant<TerrainDirections, PlannedDirections, FlatTile>;

// The horizon options a terrain's geometry is computed with.
HorizonOptions horizonOptionsFor(const ServedTerrain& terrain);

// Texels of margin kept around a per-tile geometry: what lighting the tile reads past it
// (relightApron) for the lighting requests get. Requests cannot set the interreflection
// radius (lightingFromRequest keeps the engine's), so that is the engine's default's.
int tileMargin();

// A tile's geometry covers the tile and tileMargin() around it (clipped to the level).
Window geometryRegion(const ServedTerrain& terrain, int level, const Window& tile);

// The geometry over `region` of a level with `work`'s horizons: for `tile` (x, y) from its
// surroundings (windowed terrains, flat tiles), or, without a tile, the whole held level.
// The horizons come through `shared`: from its disk cache when that holds them, computed
// once across replicas otherwise. For an in-memory terrain the caller holds its edit lock
// (shared).
struct ComputedGeometry {
  std::shared_ptr<const LightingGeometry> geometry;
  bool from_disk = false;
};
ComputedGeometry computeGeometry(const ServedTerrain& terrain, int level,
                                 const std::optional<std::pair<int, int>>& tile,
                                 const HorizonWork& work, const Window& region,
                                 const HorizonMethod& method, Executor& executor,
                                 SharedHorizons& shared);

// The horizon at one grid azimuth (radians) over the texels of a geometry computeGeometry
// made for the same arguments (its region and work; not FlatTile): the sun's own horizon
// (LightingParams::sun_horizon). In memory the level's, with the same method and options
// (its one-direction walk where it has one); windowed the tile's, from its near window and
// the far field beyond as its geometry's, four directions turned onto the azimuth.
std::vector<float> horizonAlong(const ServedTerrain& terrain, int level,
                                const std::optional<std::pair<int, int>>& tile,
                                const HorizonWork& work, const Window& region, double azimuth,
                                const HorizonMethod& method, Executor& executor);

// The pilot of tile (x, y): what its geometry will see (geometryRegion, its apron and far
// field), for adaptive quality. For an in-memory terrain the caller holds its edit lock.
TilePilot pilotTileAt(const ServedTerrain& terrain, int level, int x, int y, Executor& executor);

// Bytes held by a lighting geometry (for the cache budget), and by one of `texels` texels
// and `directions` directions.
std::size_t footprint(const LightingGeometry& g);
std::size_t footprint(std::size_t texels, int directions);

}  // namespace terralux::service
