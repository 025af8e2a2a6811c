// One lit tile: the work a lightmap job does on a worker, from the request model to the
// reply message. The service's scheduler calls it; so does bench/service_bench's engine
// baseline, so that the service's overhead is measured against exactly this work.
#pragma once

#include <stdexcept>
#include <string>

#include "service/geometry_cache.h"
#include "service/tile_request.h"
#include "terralux/v1/terralux.pb.h"

namespace terralux::service {

// A result that is not a number anywhere: an error, never an OK tile of NaN. Its message
// holds no server detail, so the client sees it as it is.
struct NonFiniteResult : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Computes the tile of `job` into `out`: its geometry from `cache`, relit with its apron, the
// finiteness check, the encoding, the sun given back, stats and quality. Throws
// NonFiniteResult, geo::RasterError (an unreadable raster) or InvalidInput.
void computeTile(const ServedTerrain& terrain, GeometryCache& cache, const TileRequest& request,
                 const TileJob& job, const std::string& replica, v1::LightmapTile& out);

}  // namespace terralux::service
