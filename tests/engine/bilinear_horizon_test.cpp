// The horizon over the bilinear surface, where its exact form is not at the grid's samples:
// the top of a cell's parabola between two kinks of a ray, the far field seen from a texel
// on a crest between two of the sweep's lines, and the end of a radius between samples.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/horizon.h"
#include "scenes.h"

namespace terralux::test {
namespace {

// A saddle cell three diagonal steps north-east of the texel: the corners on the ray are 0,
// the two off it H, so along the ray the surface is 2 H u (1 - u), u from 0 to 1 across the
// cell, and 0 at both of the ray's kinks there. Every method must see it: the largest of
// 2 H u (1 - u) / (d1 + u L), L the diagonal and d1 = 2 L, is at u = sqrt(6) - 2.
TEST(BilinearHorizon, TheTopOfASaddleCellOnTheRayIsSeen) {
  constexpr double kCell = 10, kH = 40;
  Heightfield f(64, 64, kCell, kCell);
  const int c = 20, r = 40;
  f.set(c + 3, r - 2, kH);  // off the ray: east of its entry corner ...
  f.set(c + 2, r - 3, kH);  // ... and north of it
  HorizonOptions o;
  o.directions = 8;  // direction 1: 45 degrees, along the cells' diagonals
  const double length = std::sqrt(2.0) * kCell, u = std::sqrt(6.0) - 2;
  const double expected = std::atan(2 * kH * u * (1 - u) / (2 * length + u * length));
  for (const auto& m : exactMethods())
    EXPECT_NEAR(horizonsAt(m, f, c, r, o)[1], expected, 1e-5) << m;
}

// The same cell tilted: its far corner on the ray raised by E, so along the ray the surface
// is 2 H u (1 - u) + E u^2 and the cell's two kinks differ. The top is found by sampling that
// function densely, not from the methods' closed form.
TEST(BilinearHorizon, TheTopOfATiltedSaddleCellOnTheRayIsSeen) {
  constexpr double kCell = 10, kH = 40, kE = 12;
  Heightfield f(64, 64, kCell, kCell);
  const int c = 20, r = 40;
  f.set(c + 3, r - 2, kH);
  f.set(c + 2, r - 3, kH);
  f.set(c + 3, r - 3, kE);  // the exit corner, on the ray
  HorizonOptions o;
  o.directions = 8;
  const double length = std::sqrt(2.0) * kCell;
  double best = 0;
  for (int i = 0; i <= 1000000; ++i) {
    const double u = i * 1e-6;
    best = std::max(best, (2 * kH * u * (1 - u) + kE * u * u) / ((2 + u) * length));
  }
  const double expected = std::atan(best);
  ASSERT_GT(expected, std::atan(kE / (3 * length)) + 0.05);  // the top, well above the kink
  for (const auto& m : exactMethods())  // the sweep's fastAtan errs by up to 1.2e-5
    EXPECT_NEAR(horizonsAt(m, f, c, r, o)[1], expected, 2e-5) << m;
}

// A crest along the rows (z = -A |row - 32|) and, 100 columns east, a wall of 500 m across
// all rows. Looking 80 degrees east of north, every texel on the crest sees the wall's top,
// and so does each of the sweep's lines either side of it, from its own height on the flank:
// A delta (1 - delta) below the crest. Blending their slopes as seen from those heights put
// the texel that much lower (1.6e-3 rad at delta = 1/2); seen from the texel's own height,
// moved onto each line along its column, they agree with the exact horizon.
TEST(BilinearHorizon, ACrestTexelSeesTheFarFieldFromItsOwnHeight) {
  constexpr double kCell = 30, kA = 10, kWall = 500;
  Heightfield f(200, 64, kCell, kCell);
  for (int row = 0; row < 64; ++row)
    for (int col = 0; col < 200; ++col)
      f.set(col, row, static_cast<float>(col >= 150 ? kWall : -kA * std::abs(row - 32)));
  HorizonOptions o;
  o.directions = 36;  // direction 8: 80 degrees
  InlineExecutor ex;
  const HorizonField sweep = makeHorizonMethod("sweep")->compute(f, o, ex);
  double worst = 0;
  for (int col = 40; col <= 60; ++col) {
    const double exact = referenceHorizon(f, col, 32, sweep.azimuth(8), o);
    EXPECT_GT(exact, 0.14);  // the wall, not the crest's own flanks
    worst = std::max(worst, std::fabs(sweep.at(8, col, 32) - exact));
  }
  EXPECT_LT(worst, 1e-4);
}

// A radius that ends between two samples on ground that curves up along the ray: the
// horizon is the ground at the radius itself (linear between the two columns there).
TEST(BilinearHorizon, TheEndOfARadiusIsSeen) {
  constexpr double kCell = 10, kRadius = 256.3;
  const Heightfield f = sampled(64, 8, kCell, [](double x, double) { return 0.001 * x * x; });
  HorizonOptions o;
  o.directions = 4;  // direction 1: east
  o.max_distance = kRadius;
  const double z0 = 0.001 * 250 * 250, z1 = 0.001 * 260 * 260;
  const double expected = std::atan((z0 + (z1 - z0) * (kRadius - 250) / kCell) / kRadius);
  EXPECT_NEAR(referenceHorizon(f, 0, 4, kPi / 2, o), expected, 1e-7);
  EXPECT_NEAR(horizonsAt("sweep", f, 0, 4, o)[1], expected, 1e-5);
}

}  // namespace
}  // namespace terralux::test
