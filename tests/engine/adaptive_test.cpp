// The adaptive planner: nothing to do on a flat tile that nothing overlooks, more directions
// for rougher terrain, and an error estimate that falls with the directions.
#include <gtest/gtest.h>

#include "engine/adaptive.h"
#include "engine/terrain_generator.h"

namespace terralux::test {
namespace {

TEST(Adaptive, FlatTileThatNothingOverlooksNeedsNoHorizons) {
  const Heightfield f(96, 96, 30, 30, std::vector<float>(96 * 96, 120.f));
  const TilePlan p = planTile(f, 16, 16, 64, 64, 0.5, 120.0);
  EXPECT_FALSE(p.horizons);
  // The same tile below a higher terrain elsewhere must be computed.
  EXPECT_TRUE(planTile(f, 16, 16, 64, 64, 0.5, 900.0).horizons);
}

TEST(Adaptive, RougherTerrainGetsMoreDirections) {
  TerrainSpec smooth, rough;
  smooth.width = smooth.height = rough.width = rough.height = 160;
  smooth.relief = 100;
  rough.relief = 2500;
  rough.feature_size = 2000;
  const TilePlan a = planTile(generateTerrain(smooth), 16, 16, 128, 128, 0.5, 1e9);
  const TilePlan b = planTile(generateTerrain(rough), 16, 16, 128, 128, 0.5, 1e9);
  std::printf("smooth: %d directions (estimate %.3f deg); rough: %d (%.3f)\n", a.directions,
              a.estimate_deg, b.directions, b.estimate_deg);
  EXPECT_LT(a.directions, b.directions);
  EXPECT_LE(a.estimate_deg * 1.15, 0.5 + 1e-9);
  EXPECT_LE(b.estimate_deg * 1.15, 0.5 + 1e-9);
}

TEST(Adaptive, EstimateFallsWithDirectionsToTheMethodFloor) {
  double previous = 1e9;
  for (int d : {4, 8, 16, 32, 64, 128}) {
    const double e = estimatedError(1.0, d);
    EXPECT_LT(e, previous);
    previous = e;
  }
  EXPECT_NEAR(estimatedError(0.0, 16), 0.025, 1e-12);
  EXPECT_THROW(planTile(Heightfield(8, 8, 1, 1), 0, 0, 8, 8, 0.0, 0), InvalidInput);
}

}  // namespace
}  // namespace terralux::test
