#include <gtest/gtest.h>

#include <cmath>

#include "engine/heightfield.h"
#include "scenes.h"

namespace terralux::test {
namespace {

// Horn's stencil is exact on planes, in the interior and on the border, for dx != dy.
TEST(Normals, ExactOnPlanesWithAnisotropicCells) {
  Heightfield f(9, 7, 2.0, 5.0);
  const double gx = 0.3, gy = -0.7;  // dz/dx (east), dz/dy (north)
  for (int r = 0; r < f.height(); ++r)
    for (int c = 0; c < f.width(); ++c)
      f.set(c, r, static_cast<float>(gx * xOf(f, c) + gy * yOf(f, r)));
  const double len = std::sqrt(gx * gx + gy * gy + 1);
  for (const Vec3& n : computeNormals(f)) {
    EXPECT_NEAR(n.x, -gx / len, 1e-6);
    EXPECT_NEAR(n.y, -gy / len, 1e-6);
    EXPECT_NEAR(n.z, 1 / len, 1e-6);
  }
}

TEST(Heightfield, RejectsBadGrids) {
  EXPECT_THROW(Heightfield(0, 5, 1, 1), InvalidInput);
  EXPECT_THROW(Heightfield(5, 5, 0, 1), InvalidInput);
  EXPECT_THROW(Heightfield(5, 5, 1, -2), InvalidInput);
  EXPECT_THROW(Heightfield(5, 5, NAN, 1), InvalidInput);
  EXPECT_THROW(Heightfield(2, 2, 1, 1, std::vector<float>(3)), InvalidInput);
}

// Non-finite heights become voids and are filled from their neighbours: nothing non-finite
// is left for rays to meet, and the fill stays within the range of the valid heights.
TEST(Heightfield, NonFiniteHeightsBecomeFilledVoids) {
  std::vector<float> h(25, 10.0f);
  for (int i = 0; i < 5; ++i) h[i] = 20.0f;
  h[12] = NAN;
  h[13] = INFINITY;
  h[7] = -INFINITY;
  const Heightfield f(5, 5, 1, 1, h);
  EXPECT_TRUE(f.hasVoids());
  EXPECT_TRUE(f.isVoid(2, 2));
  EXPECT_TRUE(f.isVoid(3, 2));
  EXPECT_TRUE(f.isVoid(2, 1));
  EXPECT_FALSE(f.isVoid(0, 0));
  for (float v : f.heights()) {
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_GE(v, 10.0f);
    EXPECT_LE(v, 20.0f);
  }
}

TEST(Heightfield, AllVoidIsFlat) {
  const Heightfield f(3, 3, 1, 1, std::vector<float>(9, NAN));
  for (float v : f.heights()) EXPECT_EQ(v, 0.0f);
}

}  // namespace
}  // namespace terralux::test
