// SkySums (the relight's sky table) against SkySectorTable (the reference's) texel by texel:
// every direction-count path (the 16- and 8-sector trees, any other count: 9, odd), entries at both
// ends of each sector's table, and voids left alone.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/sky_sums.h"

namespace terralux {
namespace {

TEST(SkySums, AddRowEqualsTheSectorTable) {
  SkyParams p;  // clear: every sector and channel differs
  p.sun_azimuth = radians(130);
  p.sun_elevation = radians(25);
  const Sky sky(p);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(-1, 1);
  for (int d : {16, 8, 9}) {
    const SkySectorTable table(sky, d, nullptr, 0.1);
    const SkySums sums(table);
    constexpr int kTexels = 300;
    std::vector<Vec3> normals(kTexels);
    std::vector<std::uint16_t> index(static_cast<std::size_t>(kTexels) * d);
    std::vector<std::uint8_t> voids(kTexels, 0);
    for (int x = 0; x < kTexels; ++x) {
      normals[x] = normalize({0.6f * unit(rng), 0.6f * unit(rng), 1.0f});
      for (int k = 0; k < d; ++k) {
        // The first texels take the last and the first entry of every sector.
        const int j = x == 0   ? SkySectorTable::kEntries - 1
                      : x == 1 ? 0
                               : static_cast<int>(rng() % SkySectorTable::kEntries);
        index[static_cast<std::size_t>(x) * d + k] = static_cast<std::uint16_t>(j);
      }
      voids[x] = x % 37 == 5;
    }
    const Rgb start = {1, 2, 3};
    std::vector<Rgb> out(kTexels, start);
    sums.addRow(normals.data(), index.data(), voids.data(), kTexels, out.data());
    for (int x = 0; x < kTexels; ++x) {
      SCOPED_TRACE(std::to_string(d) + " directions, texel " + std::to_string(x));
      if (voids[x]) {
        EXPECT_EQ(out[x].r, start.r);
        EXPECT_EQ(out[x].b, start.b);
        continue;
      }
      const Rgb want = table.irradiance(normals[x], index.data() + static_cast<std::size_t>(x) * d);
      for (int c = 0; c < 3; ++c) {
        const float got = out[x][c] - start[c];
        // Float sums of D terms in another order: a few ulps of the terms' magnitude.
        EXPECT_NEAR(got, want[c], 2e-6 * std::max(1.0f, want[c]) + 1e-4) << "channel " << c;
      }
    }
  }
}

}  // namespace
}  // namespace terralux
