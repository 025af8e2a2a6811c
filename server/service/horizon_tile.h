// The replies of a tile's data for a client that lights on its own: horizon angles (bytes or
// half floats) and normals from the cached geometry (GetHorizonTile, StreamHorizonTiles), and
// heights (GetElevationTile, StreamHorizonTiles with_elevation).
#pragma once

#include <stdexcept>

#include "service/geometry_cache.h"
#include "terralux/v1/terralux.pb.h"

namespace terralux::service {

void fillHorizonTile(GeometryCache& cache, const ServedTerrain& terrain,
                     const v1::GetHorizonTileRequest& request, v1::HorizonTile* response);

// The heights of `tile` (checked by the caller), NaN for voids.
void fillElevationTile(const ServedTerrain& terrain, const v1::TileId& tile,
                       v1::ElevationTile* response);

// Edits kept coming between a tile's horizons and its heights (ABORTED: ask again).
struct TerrainChanged : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Horizons and heights of one terrain version (StreamHorizonTiles with_elevation): the
// heights are read under the terrain's edit lock, with the geometry only if it is of the
// version the terrain has then; else again (an edit came between), 8 tries, then
// TerrainChanged.
void fillHorizonTileWithElevation(GeometryCache& cache, const ServedTerrain& terrain,
                                  const v1::GetHorizonTileRequest& request,
                                  v1::HorizonTile* response);

}  // namespace terralux::service
