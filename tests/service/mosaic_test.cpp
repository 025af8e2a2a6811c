// client::Mosaic: tiles placed in any order give the same image, where neighbours disagree on
// their shared edge samples too (a windowed terrain lights each tile from its own window).
#include <gtest/gtest.h>

#include <cstring>
#include <utility>
#include <vector>

#include "client.h"

namespace terralux::client {
namespace {

// A tile of tileSize + 1 samples a side, every channel of every sample `value`.
v1::LightmapTile flatTile(int x, int y, int tileSize, float value) {
  v1::LightmapTile t;
  t.mutable_tile()->set_x(x);
  t.mutable_tile()->set_y(y);
  t.set_width(tileSize + 1);
  t.set_height(tileSize + 1);
  t.set_encoding(v1::ENCODING_RGB_FLOAT);
  const std::vector<float> v(static_cast<std::size_t>(tileSize + 1) * (tileSize + 1) * 3, value);
  t.set_data(std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float)));
  return t;
}

TEST(Mosaic, SharedEdgesAreTheFirstTilesWhateverTheOrder) {
  constexpr int kTile = 4;
  // 2 x 2 tiles, each its own value: every shared edge disagrees.
  std::vector<v1::LightmapTile> tiles;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) tiles.push_back(flatTile(x, y, kTile, 1.0f + x + 2 * y));
  Mosaic inOrder(kTile, 0, 0, 1, 1, 9, 9), reversed(kTile, 0, 0, 1, 1, 9, 9);
  for (const auto& t : tiles) inOrder.place(t);
  for (auto it = tiles.rbegin(); it != tiles.rend(); ++it) reversed.place(*it);
  EXPECT_EQ(inOrder.rgb(), reversed.rgb());
  auto at = [&](const Mosaic& m, int x, int y) { return m.rgb()[(y * m.width() + x) * 3]; };
  EXPECT_EQ(at(reversed, kTile, 1), 1.0f);         // tiles (0, 0) and (1, 0) share x = 4
  EXPECT_EQ(at(reversed, 1, kTile), 1.0f);         // (0, 0) and (0, 1) share y = 4
  EXPECT_EQ(at(reversed, kTile, kTile), 1.0f);     // all four share the corner
  EXPECT_EQ(at(reversed, kTile + 1, kTile), 2.0f); // (1, 0) over (1, 1)
  EXPECT_EQ(at(reversed, kTile + 2, kTile + 2), 4.0f);
  // Without the first tile its neighbours' edges stand.
  Mosaic missing(kTile, 0, 0, 1, 1, 9, 9);
  for (std::size_t i = 1; i < tiles.size(); ++i) missing.place(tiles[i]);
  EXPECT_EQ(at(missing, kTile, 1), 2.0f);
  EXPECT_EQ(at(missing, 1, kTile), 3.0f);
  EXPECT_EQ(at(missing, 1, 1), 0.0f);
}

}  // namespace
}  // namespace terralux::client
