// GetHorizonTile's reply: a tile's horizon angles (bytes or half floats) and normals, from
// the cached geometry.
#pragma once

#include "service/geometry_cache.h"
#include "terralux/v1/terralux.pb.h"

namespace terralux::service {

void fillHorizonTile(GeometryCache& cache, const ServedTerrain& terrain,
                     const v1::GetHorizonTileRequest& request, v1::HorizonTile* response);

}  // namespace terralux::service
