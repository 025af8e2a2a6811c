// GetSkyTable: the service's sky model and atmosphere as small per-state tables, so that a
// client relighting from horizon tiles on its own GPU (terralux-view) lights with the same sky
// and sun as the server's lightmaps without a copy of the engine's models.
#pragma once

#include <grpcpp/grpcpp.h>

#include "service/terrain_registry.h"
#include "terralux/v1/terralux.pb.h"

namespace terralux::service {

// Fills `out` for `request`; INVALID_ARGUMENT (naming the field) for a bad request,
// NOT_FOUND for an unknown terrain, RESOURCE_EXHAUSTED over `maxSteps` steps or a reply over
// `maxBytes`.
grpc::Status fillSkyTable(const TerrainRegistry& terrains, int maxSteps, std::size_t maxBytes,
                          const v1::GetSkyTableRequest& request, v1::SkyTable* out);

}  // namespace terralux::service
