// Lightmap tiles into the encodings of the API: half-float RGB, 8-bit sRGB, OpenEXR bytes.
#pragma once

#include <span>
#include <string>

#include "engine/color.h"
#include "service/tile_request.h"
#include "terralux/v1/terralux.pb.h"

namespace terralux::service {

// Fills tile.data and tile.encoding from linear RGB samples (width * height).
void encodeTile(std::span<const Rgb> values, int width, int height, TileEncoding encoding,
                double exposure, v1::LightmapTile& tile);

// Half-float bits of a float (round to nearest even), as OpenEXR's half.
std::uint16_t halfBits(float value);

}  // namespace terralux::service
