// Colour when the user gives no image: a hypsometric palette from elevation and slope (grass
// low and gentle, rock on steep slopes, snow high up), and the tiling detail texture.
#pragma once

#include <cstdint>
#include <vector>

#include "tile_data.h"

namespace terralux::render {

// sRGB RGB8 per sample of the tile, from its heights and their slopes. minHeight and
// maxHeight are the terrain's (the palette spans them).
std::vector<std::uint8_t> hypsometricColour(const TileData& tile, double minHeight,
                                            double maxHeight);

// A size x size single-channel tiling noise texture with mean 128: multiplied in at twice its
// value, it modulates brightness around 1 and leaves the mean unchanged.
std::vector<std::uint8_t> detailTexture(int size);

}  // namespace terralux::render
