// A terrain tile as the renderer needs it: heights for the mesh, the server's lightmap, and
// where it lies. World coordinates: x east, y north, z up, metres; the terrain's sample
// (0, 0) at level 0 is the origin.
#pragma once

#include <compare>
#include <cstdint>
#include <vector>

namespace terralux::render {

struct TileKey {
  int level = 0, x = 0, y = 0;
  auto operator<=>(const TileKey&) const = default;
};

// What one tile's relight needs from GetHorizonTile.
struct HorizonData {
  int width = 0, height = 0, directions = 0;
  std::vector<std::uint16_t> angles;  // half floats (radians), plane k at [k * w * h]
  std::vector<float> normals;         // 3 floats (x east, y north, z up) per sample
};

struct TileData {
  TileKey key;
  int width = 0, height = 0;       // samples (tile_size + 1 per side, fewer at the edges)
  double dx = 1, dy = 1;           // metres between samples at this level
  double origin_x = 0, origin_y = 0;  // world position of sample (0, 0)
  std::vector<float> heights;      // width * height, row 0 north; NaN = void (not filled)
  std::vector<std::uint8_t> voids;  // 1 where the terrain has a void, filled or not; empty: none
  std::vector<float> lightmap;     // linear RGB (3 per sample); empty until lit
  std::vector<std::uint8_t> colour;  // sRGB RGB8 (3 per sample); empty: the palette
  std::uint64_t lighting = 0;      // which lighting the lightmap is for
  HorizonData horizons;            // with TileStreamer::Source::kHorizons instead of a lightmap
};

}  // namespace terralux::render
