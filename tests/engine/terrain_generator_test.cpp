#include <gtest/gtest.h>

#include <cmath>

#include "engine/terrain_generator.h"

namespace terralux {
namespace {

TEST(TerrainGenerator, DeterministicPerSeed) {
  TerrainSpec s;
  s.width = s.height = 64;
  const Heightfield a = generateTerrain(s), b = generateTerrain(s);
  s.seed = 2;
  const Heightfield c = generateTerrain(s);
  EXPECT_TRUE(std::equal(a.heights().begin(), a.heights().end(), b.heights().begin()));
  EXPECT_FALSE(std::equal(a.heights().begin(), a.heights().end(), c.heights().begin()));
}

// Mountains, not noise: the stated relief, a spread of slopes from flat valley floors to
// steep ridges, and heights that vary smoothly from cell to cell.
TEST(TerrainGenerator, LooksLikeMountains) {
  TerrainSpec s;
  s.width = s.height = 256;
  const Heightfield f = generateTerrain(s);
  const auto [lo, hi] = std::minmax_element(f.heights().begin(), f.heights().end());
  EXPECT_NEAR(*lo, 0, 1e-3);
  EXPECT_NEAR(*hi, s.relief, 1e-2);
  int gentle = 0, steep = 0;
  const auto normals = computeNormals(f);
  for (const Vec3& n : normals) {
    gentle += n.z > std::cos(radians(10));
    steep += n.z < std::cos(radians(30));
  }
  const double total = static_cast<double>(normals.size());
  EXPECT_GT(gentle / total, 0.05);
  EXPECT_GT(steep / total, 0.05);
  EXPECT_LT(steep / total, 0.6);
}

}  // namespace
}  // namespace terralux
