// The adaptive planner: nothing to do on a flat tile that nothing overlooks, more directions
// for rougher terrain, and an error estimate that falls with the directions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/adaptive.h"
#include "engine/horizon.h"
#include "engine/terrain_generator.h"

namespace terralux::test {
namespace {

// The mean error (degrees) over the texels of [x0, x0 + w) x [y0, y0 + h) and the azimuths of
// `truth` of max(h, 0) from a sweep of D directions, read between its directions as lighting
// reads it (linearly), against `truth`, a sweep of many more directions: what a plan's
// tolerance bounds (adaptive.h). Every other texel each way: the mean moves by little.
double measuredError(const Heightfield& f, const HorizonField& truth, int x0, int y0, int w,
                     int h, int directions) {
  InlineExecutor ex;
  HorizonOptions o;
  o.directions = directions;
  const HorizonField coarse = makeHorizonMethod("sweep")->compute(f, o, ex);
  double sum = 0;
  long n = 0;
  for (int r = y0; r < y0 + h; r += 2)
    for (int c = x0; c < x0 + w; c += 2, ++n) {
      const std::size_t texel = static_cast<std::size_t>(r) * f.width() + c;
      for (int k = 0; k < truth.directions(); ++k)
        sum += std::fabs(std::max(coarse.interpolated(truth.azimuth(k), texel), 0.0f) -
                         std::max(truth.at(k, c, r), 0.0f));
    }
  return degrees(sum / (static_cast<double>(n) * truth.directions()));
}

// A plan for `tolerance` is right and not wasteful: its directions meet the tolerance against
// a 37-direction truth (exact at its own azimuths; prime, so that no count of the ladder
// shares them but north), and the next cheaper count of the ladder would miss it or come
// within a factor of 2 of it (the estimate is right in the median and 1.08 to 1.22 times low
// at the 95th percentile, so a plan that aims below the tolerance by its margin leaves its
// cheaper neighbour above half the tolerance; a planner that over-pays by 3x does not).
void expectPlanMeetsTheTolerance(const Heightfield& f, const TilePlan& plan, double tolerance,
                                 const char* name) {
  InlineExecutor ex;
  HorizonOptions o;
  o.directions = 37;
  const HorizonField truth = makeHorizonMethod("sweep")->compute(f, o, ex);
  const double chosen = measuredError(f, truth, 16, 16, 128, 128, plan.directions);
  const auto rung = std::find(kPlanDirections.begin(), kPlanDirections.end(), plan.directions);
  ASSERT_NE(rung, kPlanDirections.end()) << plan.directions;
  std::printf("  %s: %d directions measure %.3f deg (estimate %.3f)", name, plan.directions,
              chosen, plan.estimate_deg);
  EXPECT_LE(chosen, tolerance) << name;
  if (rung != kPlanDirections.begin()) {
    const double cheaper = measuredError(f, truth, 16, 16, 128, 128, *(rung - 1));
    std::printf("; %d directions %.3f deg", *(rung - 1), cheaper);
    EXPECT_GT(cheaper, tolerance / 2) << name << ": " << *(rung - 1) << " directions would do";
  }
  std::printf("\n");
}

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
  const Heightfield fs = generateTerrain(smooth), fr = generateTerrain(rough);
  const TilePlan a = planTile(fs, 16, 16, 128, 128, 0.5, 1e9);
  const TilePlan b = planTile(fr, 16, 16, 128, 128, 0.5, 1e9);
  EXPECT_LT(a.directions, b.directions);
  expectPlanMeetsTheTolerance(fs, a, 0.5, "smooth");
  expectPlanMeetsTheTolerance(fr, b, 0.5, "rough");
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

// A tolerance below what 128 directions give a tile is clamped to the smallest it can meet,
// and said so; every such tolerance gets the same plan. The expected floor is the documented
// estimate, (16 / 128)^1.22 e16 in quadrature with 0.025 degrees, times the margin 1.15.
TEST(Adaptive, TolerancesBelowTheFloorAreClampedToOnePlan) {
  TilePilot pilot;
  pilot.e16_deg = 1.0;
  const double floor = std::hypot(std::pow(16.0 / 128, 1.22), 0.025) * 1.15;
  EXPECT_NEAR(smallestTolerance(pilot), floor, 1e-12);
  EXPECT_NEAR(smallestTolerance(pilot.e16_deg), floor, 1e-12);
  for (const double tolerance : {1e-6, 0.001, 0.002, 0.05}) {
    const TilePlan p = choosePlan(pilot, tolerance);
    EXPECT_EQ(p.directions, 128) << tolerance;
    EXPECT_NEAR(p.clamped_deg, floor, 1e-12) << tolerance;
    EXPECT_LE(p.estimate_deg * 1.15, floor * (1 + 1e-12));
  }
  // Met at the floor itself and above it: nothing clamped.
  EXPECT_EQ(choosePlan(pilot, floor).clamped_deg, 0);
  EXPECT_EQ(choosePlan(pilot, floor).directions, 128);
  EXPECT_EQ(choosePlan(pilot, 1.0).clamped_deg, 0);
  EXPECT_LT(choosePlan(pilot, 1.0).directions, 128);
  // Smooth ground: the method's floor alone, 0.025 degrees with the margin.
  TilePilot smooth;
  EXPECT_NEAR(choosePlan(smooth, 0.001).clamped_deg, 0.025 * 1.15, 1e-12);
}

}  // namespace
}  // namespace terralux::test
