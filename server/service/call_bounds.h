// What a call may hold at most, from its request alone, before any work: the bytes of its
// reply (for the message limit) and what it keeps in memory while it is in progress (for the
// memory budget). A reply is counted twice where gRPC holds it serialised beside the message.
#pragma once

#include <cstddef>

#include "service/served_terrain.h"
#include "service/tile_request.h"

namespace terralux::service {

// Samples of a tile: its window's, or the most any tile of the terrain has ((T + 1)^2).
std::size_t tileSamples(const ServedTerrain& terrain, int level, int x, int y);
std::size_t largestTileSamples(const ServedTerrain& terrain);

// Bytes of one reply of `samples` samples, at most; withVoidMask: with a void fill's mask.
std::size_t lightmapReplyBytes(std::size_t samples, TileEncoding encoding,
                               bool withVoidMask = false);
std::size_t horizonReplyBytes(std::size_t samples, int directions, bool halfFloat,
                              bool withElevation);
std::size_t elevationReplyBytes(std::size_t samples);

// Bytes a unary call holds while in progress: its reply, serialised once more; for a
// lightmap also the relit window around the tile (`margin` texels each side).
std::size_t unaryReplyBytes(std::size_t replyBytes);
std::size_t unaryLightmapBytes(const ServedTerrain& terrain, std::size_t replyBytes);
// Bytes a stream holds: `window` finished replies waiting to be written and the one being
// written, serialised once more.
std::size_t streamBytes(std::size_t replyBytes, std::size_t window);
// A stream's window: `wanted` (two tiles a worker), narrowed so that its bytes stay within a
// quarter of the memory budget `limit`, and at least 1 (a stream of replies that large is
// refused by the budget itself).
std::size_t streamWindow(std::size_t replyBytes, std::size_t limit, std::size_t wanted);

}  // namespace terralux::service
