// A tile's triangle mesh: one vertex per sample, and skirts, a strip hanging down from every
// edge, so that neighbouring tiles at different levels (whose edge heights differ) leave no
// crack between them.
#pragma once

#include <cstdint>
#include <vector>

#include "tile_data.h"

namespace terralux::render {

struct MeshVertex {
  float x, y, z;  // world metres, relative to the tile's origin (precision on big terrains)
  float u, v;     // texture coordinates of the tile's textures (sample centres)
};

struct TerrainMesh {
  std::vector<MeshVertex> vertices;
  std::vector<std::uint32_t> indices;  // triangles
};

// skirtDepth: metres the skirts reach below the edge (0: no skirts). Voids are drawn at the
// tile's lowest valid height.
TerrainMesh buildMesh(const TileData& tile, float skirtDepth);

}  // namespace terralux::render
