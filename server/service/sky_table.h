// GetSkyTable: the service's sky model and atmosphere as small per-state tables, so that a
// client relighting from horizon tiles on its own GPU (terralux-view) lights with the same sky
// and sun as the server's lightmaps without a copy of the engine's models.
#pragma once

#include <grpcpp/grpcpp.h>

#include "service/terrain_registry.h"
#include "terralux/v1/terralux.pb.h"

namespace terralux::service {

// The sector tables one call may compute (states x directions): each is the engine's whole
// table of SkySectorTable::kEntries entries, about 0.13 ms of a core, so that no call costs
// more than about 9 s of one, whatever `entries` it asks for.
inline constexpr long kMaxSkySectorTables = 65536;

// The request checked before any work, from its fields and the terrain's direction count
// alone: INVALID_ARGUMENT (naming the field) for a bad request, NOT_FOUND for an unknown
// terrain, RESOURCE_EXHAUSTED over `maxSteps` steps, over kMaxSkySectorTables, or for a reply
// over `maxBytes`. `replyBytes`, when OK: the most the reply can take.
grpc::Status checkSkyTable(const TerrainRegistry& terrains, int maxSteps, std::size_t maxBytes,
                           const v1::GetSkyTableRequest& request, std::size_t* replyBytes);

// Fills `out` for `request` after checking it as checkSkyTable does.
grpc::Status fillSkyTable(const TerrainRegistry& terrains, int maxSteps, std::size_t maxBytes,
                          const v1::GetSkyTableRequest& request, v1::SkyTable* out);

}  // namespace terralux::service
