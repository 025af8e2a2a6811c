#include "terrain_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace terralux::render {

TerrainMesh buildMesh(const TileData& t, float skirtDepth) {
  TerrainMesh m;
  const int w = t.width, h = t.height;
  float low = std::numeric_limits<float>::infinity();
  for (float z : t.heights)
    if (std::isfinite(z)) low = std::min(low, z);
  if (!std::isfinite(low)) low = 0;
  auto vertex = [&](int c, int r, float dz) {
    const float z = t.heights[static_cast<std::size_t>(r) * w + c];
    // Texture coordinates hit sample centres: texel i of a w-wide texture is at (i + 0.5) / w.
    return MeshVertex{static_cast<float>(c * t.dx), static_cast<float>(-r * t.dy),
                      (std::isfinite(z) ? z : low) - dz, (c + 0.5f) / w, (r + 0.5f) / h};
  };
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) m.vertices.push_back(vertex(c, r, 0));
  auto index = [w](int c, int r) { return static_cast<std::uint32_t>(r * w + c); };
  for (int r = 0; r + 1 < h; ++r)
    for (int c = 0; c + 1 < w; ++c) {
      const std::uint32_t a = index(c, r), b = index(c + 1, r), d = index(c, r + 1),
                          e = index(c + 1, r + 1);
      m.indices.insert(m.indices.end(), {a, d, b, b, d, e});
    }
  if (skirtDepth <= 0) return m;
  // Walk the border once round; each edge sample gets a copy skirtDepth lower.
  std::vector<std::pair<int, int>> ring;
  for (int c = 0; c < w; ++c) ring.emplace_back(c, 0);
  for (int r = 1; r < h; ++r) ring.emplace_back(w - 1, r);
  for (int c = w - 2; c >= 0; --c) ring.emplace_back(c, h - 1);
  for (int r = h - 2; r > 0; --r) ring.emplace_back(0, r);
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (const auto& [c, r] : ring) m.vertices.push_back(vertex(c, r, skirtDepth));
  const auto n = static_cast<std::uint32_t>(ring.size());
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    const std::uint32_t top0 = index(ring[i].first, ring[i].second);
    const std::uint32_t top1 = index(ring[j].first, ring[j].second);
    m.indices.insert(m.indices.end(), {top0, base + i, top1, top1, base + i, base + j});
  }
  return m;
}

}  // namespace terralux::render
