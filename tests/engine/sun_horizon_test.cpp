// The sun's own horizon (LightingParams::sun_horizon, HorizonMethod::computeAlong): the
// horizon at the sun's azimuth itself instead of one interpolated between the two stored
// directions around it, which on rugged ground misplaces a low sun's shadow edges.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>

#include "engine/errors.h"
#include "engine/terrain_generator.h"
#include "engine/window_lighting.h"

namespace terralux::test {
namespace {

// computeAlong gives, bit for bit, the plane compute gives a direction at the same azimuth:
// the sweep's own one-direction walk and the base class's turned four-direction computation
// (scan), with curvature, a radius and a void.
TEST(SunHorizon, ComputeAlongIsTheSameDirectionOfCompute) {
  TerrainSpec s;
  s.width = 70;
  s.height = 45;
  s.seed = 3;
  Heightfield f = generateTerrain(s);
  f.setVoid(30, 20);
  f.fillVoids();
  ThreadPool pool(2);
  HorizonOptions o;
  o.curvature = true;
  o.max_distance = 400;
  for (const char* name : {"sweep", "scan"}) {
    const auto method = makeHorizonMethod(name);
    const HorizonField all = method->compute(f, o, pool);
    for (int k : {3, 10}) {
      const std::vector<float> along = method->computeAlong(f, o, all.azimuth(k), pool);
      ASSERT_EQ(along.size(), f.size());
      std::size_t differ = 0;
      for (std::size_t i = 0; i < along.size(); ++i)
        differ += std::bit_cast<std::uint32_t>(along[i]) !=
                  std::bit_cast<std::uint32_t>(all.plane(k)[i]);
      EXPECT_EQ(differ, 0u) << name << ", direction " << k;
      EXPECT_TRUE(std::isnan(along[f.index(30, 20)])) << name << ": the void";
    }
  }
}

// A block 100 m high, 30 cells due east of texel T on flat ground, 8 directions (45 degrees
// apart) and a sun at 67.5 degrees, 8 degrees up, between the directions east and north-east.
// Along 67.5 degrees T's ray passes 10 rows north of the block: T is in sunlight. Interpolated,
// its horizon is half of east's 18.4 degrees, above the sun: T is put in shadow. With the
// sun's own horizon it is lit exactly as open ground is.
TEST(SunHorizon, ALowSunBetweenDirectionsLightsWhatItReaches) {
  Heightfield f(96, 64, 10, 10);
  for (int r = 31; r <= 33; ++r)
    for (int c = 50; c <= 52; ++c) f.set(c, r, 100);
  InlineExecutor ex;
  HorizonOptions o;
  o.directions = 8;
  const auto sweep = makeHorizonMethod("sweep");
  const LightingGeometry g(f, sweep->compute(f, o, ex), ex);
  LightingParams p;
  p.sun_azimuth = radians(67.5);
  p.sun_elevation = radians(8);
  p.sky = false;
  p.interreflection = InterreflectionMode::kNone;
  const std::vector<float> own = sweep->computeAlong(f, o, p.sun_azimuth, ex);
  const std::size_t t = f.index(20, 32), open = f.index(20, 8);
  EXPECT_NEAR(degrees(g.horizons.plane(2)[t]), 18.4, 0.2);  // east sees the block

  const auto interpolated = sunVisibility(g, p.sun_azimuth, p.sun_elevation, p.sun_radius, ex);
  EXPECT_EQ(interpolated[t], 0.0f);  // the failure the own horizon is for
  const auto visible = sunVisibility(g, p.sun_azimuth, p.sun_elevation, p.sun_radius, ex, own);
  EXPECT_EQ(visible[t], 1.0f);

  const Lightmap blended = relight(g, p, ex);
  EXPECT_EQ(blended.irradiance[t].g, 0.0f);
  p.sun_horizon = own;
  const Lightmap lit = relight(g, p, ex);
  EXPECT_GT(lit.irradiance[open].g, 0.0f);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(lit.irradiance[t][c], lit.irradiance[open][c]) << c;
}

// A window lit on its own cuts the sun's horizon as it cuts the geometry.
TEST(SunHorizon, AWindowCutsTheSunsHorizonToItself) {
  TerrainSpec s;
  s.width = s.height = 96;
  s.seed = 8;
  const Heightfield f = generateTerrain(s);
  InlineExecutor ex;
  HorizonOptions o;
  const auto sweep = makeHorizonMethod("sweep");
  const LightingGeometry g(f, sweep->compute(f, o, ex), ex);
  LightingParams p;
  p.sun_azimuth = radians(100);  // between directions 4 and 5
  p.sun_elevation = radians(6);
  const std::vector<float> own = sweep->computeAlong(f, o, p.sun_azimuth, ex);
  p.sun_horizon = own;
  const Lightmap whole = relight(g, p, ex);
  const SampleRect w{30, 41, 70, 77};
  const Lightmap part = relightWindow(g, w, p);
  double worst = 0;
  for (int y = w.y0; y < w.y1; ++y)
    for (int x = w.x0; x < w.x1; ++x)
      for (int c = 0; c < 3; ++c) {
        const double a = whole.irradiance[f.index(x, y)][c];
        const double b = part.irradiance[static_cast<std::size_t>(y - w.y0) * part.width + x - w.x0][c];
        worst = std::max(worst, std::fabs(a - b) / std::max(std::fabs(a), 1e-3));
      }
  EXPECT_LT(worst, 1e-5);
}

TEST(SunHorizon, AHorizonOfTheWrongSizeIsRefused) {
  const Heightfield f(16, 12, 10, 10);
  InlineExecutor ex;
  HorizonOptions o;
  const LightingGeometry g(f, makeHorizonMethod("sweep")->compute(f, o, ex), ex);
  const std::vector<float> tooShort(f.size() - 1, 0.0f);
  LightingParams p;
  p.sun_horizon = tooShort;
  EXPECT_THROW(relight(g, p, ex), InvalidInput);
  EXPECT_THROW(relightWindow(g, {0, 0, 8, 8}, p), InvalidInput);
  EXPECT_THROW(sunVisibility(g, p.sun_azimuth, p.sun_elevation, p.sun_radius, ex, tooShort),
               InvalidInput);
}

}  // namespace
}  // namespace terralux::test
