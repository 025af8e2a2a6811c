// The replies of a tile's data for a client that lights on its own: horizon angles (bytes or
// half floats) and normals from the cached geometry (GetHorizonTile, StreamHorizonTiles), and
// heights (GetElevationTile, StreamHorizonTiles with_elevation).
#pragma once

#include "service/geometry_cache.h"
#include "terralux/v1/terralux.pb.h"

namespace terralux::service {

void fillHorizonTile(GeometryCache& cache, const ServedTerrain& terrain,
                     const v1::GetHorizonTileRequest& request, v1::HorizonTile* response);

// The heights of `tile` (checked by the caller), NaN for voids.
void fillElevationTile(const ServedTerrain& terrain, const v1::TileId& tile,
                       v1::ElevationTile* response);

}  // namespace terralux::service
