#include "service/call_bounds.h"

#include <algorithm>

#include "service/tile_geometry.h"

namespace terralux::service {

namespace {
constexpr std::size_t kMessageOverhead = 1024;  // ids, stats, quality, field tags
}

std::size_t tileSamples(const ServedTerrain& terrain, int level, int x, int y) {
  const Window w = terrain.tileWindow(level, x, y);
  return static_cast<std::size_t>(w.w) * w.h;
}

std::size_t largestTileSamples(const ServedTerrain& terrain) {
  const auto side = static_cast<std::size_t>(terrain.tileSize()) + 1;
  return side * side;
}

std::size_t lightmapReplyBytes(std::size_t samples, TileEncoding encoding, bool withVoidMask) {
  std::size_t perSample = 6;  // half RGB, and an EXR of it (ZIP never grows it by much)
  if (encoding == TileEncoding::kRgbFloat) perSample = 12;
  if (encoding == TileEncoding::kSrgb8) perSample = 3;
  const std::size_t exrHeaders = encoding == TileEncoding::kExr ? 64 * 1024 : 0;
  if (withVoidMask) ++perSample;  // a byte a sample
  return samples * perSample + exrHeaders + kMessageOverhead;
}

std::size_t horizonReplyBytes(std::size_t samples, int directions, bool halfFloat,
                              bool withElevation) {
  const auto d = static_cast<std::size_t>(directions);
  return samples * (d * (halfFloat ? 2 : 1) + 12 + (withElevation ? 5 : 0)) + kMessageOverhead;
}

std::size_t elevationReplyBytes(std::size_t samples) { return samples * 5 + kMessageOverhead; }  // heights and the void mask

std::size_t unaryReplyBytes(std::size_t replyBytes) { return 2 * replyBytes; }

std::size_t unaryLightmapBytes(const ServedTerrain& terrain, std::size_t replyBytes) {
  const auto side = static_cast<std::size_t>(terrain.tileSize()) + 1 + 2 * tileMargin();
  // Irradiance, radiance and the encoder's copy of the relit window (3 floats a sample).
  return unaryReplyBytes(replyBytes) + side * side * 12 * 3;
}

std::size_t streamBytes(std::size_t replyBytes, std::size_t window) {
  return (window + 2) * replyBytes;
}

std::size_t streamWindow(std::size_t replyBytes, std::size_t limit, std::size_t wanted) {
  const std::size_t fits = limit / 4 / std::max<std::size_t>(replyBytes, 1);
  return std::clamp<std::size_t>(fits > 2 ? fits - 2 : 1, 1, std::max<std::size_t>(wanted, 1));
}

}  // namespace terralux::service
