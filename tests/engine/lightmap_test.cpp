#include <gtest/gtest.h>

#include <cmath>

#include "engine/interreflection.h"
#include "engine/lightmap.h"
#include "engine/terrain_generator.h"
#include "scenes.h"

namespace terralux::test {
namespace {

LightingGeometry geometryOf(const Heightfield& f, int directions = 16) {
  InlineExecutor ex;
  HorizonOptions o;
  o.directions = directions;
  return LightingGeometry(f, makeHorizonMethod("sweep")->compute(f, o, ex), ex);
}

Heightfield smallTerrain() {
  TerrainSpec s;
  s.width = s.height = 96;
  s.seed = 5;
  return generateTerrain(s);
}

// A uniform-sky lightmap (sun off, no interreflection) is L pi SVF at every texel.
TEST(Lightmap, UniformSkyEqualsLPiSvf) {
  const Heightfield f = smallTerrain();
  const LightingGeometry g = geometryOf(f);
  LightingParams p;
  p.sun = false;
  p.interreflection = InterreflectionMode::kNone;
  p.sky_params.model = SkyModelKind::kUniform;
  p.sky_params.uniform_radiance = {25, 25, 25};
  InlineExecutor ex;
  const Lightmap lm = relight(g, p, ex);
  for (std::size_t i = 0; i < g.texels(); ++i)
    ASSERT_NEAR(lm.irradiance[i].g, 25 * kPi * g.svf[i], 5e-4 * 25 * kPi) << i;  // sky.h: 5e-4
}

// The sky view factor alone (terralux-bake svf) is the lighting geometry's, value for value,
// on more than one thread, and NaN on voids.
TEST(Lightmap, SkyViewFactorsAloneAreTheGeometrys) {
  Heightfield f = smallTerrain();
  for (int c = 40; c < 44; ++c) f.setVoid(c, 50);
  InlineExecutor ex;
  const auto method = makeHorizonMethod("sweep");
  const HorizonOptions o;
  const LightingGeometry g(f, method->compute(f, o, ex), ex);
  ThreadPool pool(2);
  const BigVector<float> alone = skyViewFactors(f, method->compute(f, o, ex), pool);
  ASSERT_EQ(alone.size(), g.svf.size());
  std::size_t voids = 0;
  for (std::size_t i = 0; i < alone.size(); ++i) {
    if (f.voidMask()[i]) {
      ++voids;
      EXPECT_TRUE(std::isnan(alone[i])) << i;
    } else {
      ASSERT_EQ(alone[i], g.svf[i]) << i;
    }
  }
  EXPECT_EQ(voids, 4u);
}

// Sun only on flat open ground: E = DNI sin(e), the textbook cosine law.
TEST(Lightmap, SunOnFlatGroundFollowsTheCosineLaw) {
  const LightingGeometry g = geometryOf(Heightfield(32, 32, 10, 10));
  LightingParams p;
  p.sky = false;
  p.interreflection = InterreflectionMode::kNone;
  p.sun_elevation = radians(35);
  InlineExecutor ex;
  const Lightmap lm = relight(g, p, ex);
  const Rgb dni = directNormalIrradiance(p.sun_elevation, p.sky_params.turbidity);
  EXPECT_NEAR(lm.irradiance[g.texels() / 2 + 16].r, dni.r * std::sin(p.sun_elevation), 1e-2);
}

// Local interreflection is the closed form E / (1 - rho (1 - V)); the neighbourhood form adds
// rho E_avg (1 - V); both add nothing where the texel sees the whole sky.
TEST(Lightmap, InterreflectionForms) {
  const Heightfield f = smallTerrain();
  const LightingGeometry g = geometryOf(f);
  InlineExecutor ex;
  LightingParams p;
  p.albedo = {0.3f, 0.3f, 0.3f};
  p.interreflection = InterreflectionMode::kNone;
  const Lightmap direct = relight(g, p, ex);
  p.interreflection = InterreflectionMode::kLocal;
  const Lightmap local = relight(g, p, ex);
  p.interreflection = InterreflectionMode::kNeighbourhood;
  const Lightmap hood = relight(g, p, ex);
  for (std::size_t i = 0; i < g.texels(); ++i) {
    const float seen = 1 - g.svf[i];
    EXPECT_NEAR(local.irradiance[i].g, direct.irradiance[i].g / (1 - 0.3f * seen),
                1e-3f * (1 + direct.irradiance[i].g));
    EXPECT_GE(hood.irradiance[i].g, direct.irradiance[i].g);
  }
  const LightingGeometry flat = geometryOf(Heightfield(16, 16, 10, 10));
  const Lightmap a = relight(flat, p, ex);
  p.interreflection = InterreflectionMode::kNone;
  const Lightmap b = relight(flat, p, ex);
  EXPECT_FLOAT_EQ(a.irradiance[8 * 16 + 8].g, b.irradiance[8 * 16 + 8].g);
}

// The neighbourhood form against its definition: E_ir = rho E_avg (1 - V) with E_avg the
// brute-force mean of the direct irradiance over the (2 r + 1)^2 window of valid texels.
// Compared where the texel sees at least 2 % terrain, E_avg is within 3 % (the engine's
// separable box filter gives the same window exactly; the bound leaves room for rounding).
TEST(Lightmap, NeighbourhoodInterreflectionMatchesTheWindowMean) {
  const Heightfield f = smallTerrain();
  const LightingGeometry g = geometryOf(f);
  InlineExecutor ex;
  LightingParams p;
  p.albedo = {0.3f, 0.3f, 0.3f};
  p.interreflection = InterreflectionMode::kNone;
  const Lightmap direct = relight(g, p, ex);
  p.interreflection = InterreflectionMode::kNeighbourhood;
  for (int r : {4, 8, 16}) {
  p.interreflection_radius = r;
  const Lightmap hood = relight(g, p, ex);
  const int w = g.width, h = g.height;
  double worst = 0;
  for (int y = r; y < h - r; y += 5)
    for (int x = r; x < w - r; x += 5) {
      double sum = 0;
      for (int yy = y - r; yy <= y + r; ++yy)
        for (int xx = x - r; xx <= x + r; ++xx) sum += direct.irradiance[yy * w + xx].g;
      const double mean = sum / ((2 * r + 1) * (2 * r + 1));
      const std::size_t i = y * w + x;
      const double seen = 1 - g.svf[i];
      if (seen < 0.02) continue;
      const double got = (hood.irradiance[i].g - direct.irradiance[i].g) / (0.3 * seen);
      worst = std::max(worst, std::fabs(got - mean) / mean);
    }
  std::printf("neighbourhood interreflection, radius %d: worst relative error of E_avg %.4f\n",
              r, worst);
  EXPECT_LT(worst, 0.03) << "radius " << r;
  }
}

// Relative RMS difference of channel g over the texels in `in`.
double relativeRmsG(const Lightmap& a, const Lightmap& b, const SampleRect& in) {
  double d = 0, ref = 0;
  for (int y = in.y0; y < in.y1; ++y)
    for (int x = in.x0; x < in.x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * a.width + x;
      d += std::pow(a.irradiance[i].g - b.irradiance[i].g, 2);
      ref += std::pow(b.irradiance[i].g, 2);
    }
  return std::sqrt(d / ref);
}

// interreflectionBound is an upper bound on what interreflection changes, over all texels
// and over a window inside the apron, on rough and gentle terrain, low sun and high; with a
// tolerance above it the bounce is left out, below it the lightmap is the full one. The bound
// is also tight enough to be worth having: at most 20 times the measured change (measured up
// to 15, neighbourhood form at low sun, where max E / rms E is large), and below the largest
// tolerance a request may give in 15 of the 16 cases, so that the skip checks run (a constant
// bound of 1, or of 1e9, fails both).
TEST(Lightmap, InterreflectionBoundHoldsAndDecidesTheSkip) {
  TerrainSpec gentle;
  gentle.width = gentle.height = 96;
  gentle.relief = 60;
  const Heightfield rough = smallTerrain(), low = generateTerrain(gentle);
  InlineExecutor ex;
  int skipChecked = 0;
  for (const Heightfield* f : {&rough, &low}) {
    const LightingGeometry g = geometryOf(*f);
    for (const double elevation : {8.0, 50.0})
      for (const auto mode : {InterreflectionMode::kNeighbourhood, InterreflectionMode::kLocal})
        for (const SampleRect in : {SampleRect{}, SampleRect{16, 16, 80, 80}}) {
          LightingParams p;
          p.sun_elevation = radians(elevation);
          p.albedo = {0.3f, 0.3f, 0.3f};
          p.interreflection = InterreflectionMode::kNone;
          const Lightmap direct = relight(g, p, ex);
          p.interreflection = mode;
          p.interreflection_texels = in;
          const Lightmap full = relight(g, p, ex);
          const SampleRect all = in.empty() ? SampleRect{0, 0, g.width, g.height} : in;
          const double change = relativeRmsG(direct, full, all);
          const double bound = interreflectionBound(g, mode, p.albedo, direct.irradiance, in, ex);
          EXPECT_GT(change, 0);
          EXPECT_LE(change, bound);
          EXPECT_LE(bound, 20 * change);
          std::printf("  elevation %2.0f, %s, %s: change %.5f, bound %.5f (%.1f x)\n", elevation,
                      mode == InterreflectionMode::kLocal ? "local" : "neighbourhood",
                      in.empty() ? "all texels" : "inner window", change, bound, bound / change);
          if (bound * 1.01 >= 1) continue;  // beyond any tolerance a request may give
          ++skipChecked;
          // A tolerance just above the bound skips the bounce; just below, it does not.
          p.interreflection_tolerance = bound * 1.01;
          const Lightmap skipped = relight(g, p, ex);
          EXPECT_TRUE(skipped.interreflection_skipped);
          EXPECT_NEAR(skipped.interreflection_bound, bound, 1e-12);
          EXPECT_LE(relativeRmsG(skipped, full, all), p.interreflection_tolerance);
          p.interreflection_tolerance = bound * 0.99;
          const Lightmap kept = relight(g, p, ex);
          EXPECT_FALSE(kept.interreflection_skipped);
          EXPECT_EQ(relativeRmsG(kept, full, all), 0);
        }
    // What gentle ground saves: its bound is far below the mountains'.
    LightingParams p;
    p.interreflection = InterreflectionMode::kNone;
    const Lightmap direct = relight(g, p, ex);
    std::printf("relief %4.0f m: neighbourhood bound %.4f\n",
                f == &rough ? 2200.0 : gentle.relief,
                interreflectionBound(g, InterreflectionMode::kNeighbourhood, p.albedo,
                                     direct.irradiance, {}, ex));
  }
  EXPECT_EQ(skipChecked, 15);
}

// The normal table changes the sun term by at most the cosine error of its worst entry.
TEST(Lightmap, NormalTableStaysWithinItsBound) {
  const Heightfield f = smallTerrain();
  const LightingGeometry g = geometryOf(f);
  InlineExecutor ex;
  LightingParams p;
  p.sky = false;
  p.interreflection = InterreflectionMode::kNone;
  p.sun_elevation = radians(40);
  const Lightmap exact = relight(g, p, ex);
  p.normal_table = true;
  const Lightmap table = relight(g, p, ex);
  const Rgb dni = directNormalIrradiance(p.sun_elevation, 3);
  // |cos a - cos b| <= |a - b| for the angle between normal and sun; worst entry < 12 deg.
  for (std::size_t i = 0; i < g.texels(); ++i)
    EXPECT_LE(std::fabs(exact.irradiance[i].g - table.irradiance[i].g), dni.g * radians(12));
}

// Outside the sun's reach nothing turns NaN or negative: sun below the horizon gives a
// sky-only picture at twilight and darkness at night. At -2 degrees the picture is sky light
// only (the proto: "below the horizon gives a sky-only or dark tile"). The sun's disc (radius
// 0.27 degrees) lies wholly below the horizontal and the direct beam fades to 0 within 1 degree
// below it (lighting-model.md), so the map equals the one with the sun switched off; the clear
// sky fades linearly over the 6 degrees of civil twilight, keeping its shape at sunset
// (Preetham's sky with the sun on the horizon), so on open ground it is (6 - 2) / 6 of the
// sky-only light at sunset, and every texel that sees some sky is lit.
TEST(Lightmap, SunBelowTheHorizonIsDarkNotNan) {
  const LightingGeometry g = geometryOf(smallTerrain());
  InlineExecutor ex;
  LightingParams p;
  p.sun_elevation = radians(-30);
  const Lightmap night = relight(g, p, ex);
  for (const Rgb& e : night.irradiance) {
    ASSERT_TRUE(std::isfinite(e.g));
    EXPECT_EQ(e.g, 0.0f);
  }
  p.sun_elevation = radians(-2);
  const Lightmap dusk = relight(g, p, ex);
  for (const Rgb& e : dusk.irradiance) {
    ASSERT_TRUE(std::isfinite(e.g));
    EXPECT_GE(e.g, 0.0f);
  }
  p.sun = false;
  const Lightmap skyOnly = relight(g, p, ex);
  int lit = 0;
  for (std::size_t i = 0; i < g.texels(); ++i) {
    for (int c = 0; c < 3; ++c) ASSERT_EQ(dusk.irradiance[i][c], skyOnly.irradiance[i][c]) << i;
    if (g.svf[i] > 0.05f) {
      EXPECT_GT(dusk.irradiance[i].b, 0.0f) << i;
      ++lit;
    }
  }
  EXPECT_GT(lit, static_cast<int>(g.texels()) / 2);

  const LightingGeometry flat = geometryOf(Heightfield(32, 32, 10, 10));
  const Rgb atDusk = relight(flat, p, ex).irradiance[16 * 32 + 16];
  p.sun_elevation = 0;
  const Rgb atSunset = relight(flat, p, ex).irradiance[16 * 32 + 16];
  std::printf("open ground, sky only: sunset %.2f %.2f %.2f, -2 degrees %.2f %.2f %.2f W/m^2\n",
              atSunset.r, atSunset.g, atSunset.b, atDusk.r, atDusk.g, atDusk.b);
  for (int c = 0; c < 3; ++c) {
    EXPECT_GT(atSunset[c], 1.0f) << c;
    EXPECT_NEAR(atDusk[c], atSunset[c] * 4 / 6, 1e-4 * atSunset[c]) << c;
  }
}

TEST(Lightmap, VoidsStayNodataAndNeighboursFinite) {
  std::vector<float> h(48 * 48);
  for (int r = 0; r < 48; ++r)
    for (int c = 0; c < 48; ++c) h[r * 48 + c] = static_cast<float>(50 * std::sin(c * 0.2) + r);
  for (int r = 20; r < 24; ++r)
    for (int c = 20; c < 26; ++c) h[r * 48 + c] = NAN;
  const Heightfield f(48, 48, 10, 10, h);
  const LightingGeometry g = geometryOf(f);
  InlineExecutor ex;
  const Lightmap lm = relight(g, LightingParams{}, ex);
  for (std::size_t i = 0; i < g.texels(); ++i) {
    if (f.voidMask()[i]) {
      EXPECT_TRUE(std::isnan(lm.irradiance[i].g));
      EXPECT_TRUE(std::isnan(g.svf[i]));
    } else {
      ASSERT_TRUE(std::isfinite(lm.irradiance[i].g)) << i;
    }
  }
  // The voids only mark texels: every other texel has the SVF and the sun and sky light of the
  // same heights with the voids' samples taken as the filled heights they are for occlusion
  // (no void at all), bit for bit; the bounce alone differs, as voids are left out of its
  // neighbourhood. A range check of the SVF could not tell a neighbour darkened by the void.
  const Heightfield filled(48, 48, 10, 10,
                           std::vector<float>(f.heights().begin(), f.heights().end()));
  ASSERT_FALSE(filled.hasVoids());
  const LightingGeometry gf = geometryOf(filled);
  LightingParams direct;
  direct.interreflection = InterreflectionMode::kNone;
  const Lightmap ld = relight(g, direct, ex), lf = relight(gf, direct, ex);
  int differ = 0;
  for (std::size_t i = 0; i < g.texels(); ++i)
    if (!f.voidMask()[i]) differ += g.svf[i] != gf.svf[i] || ld.irradiance[i].g != lf.irradiance[i].g;
  EXPECT_EQ(differ, 0) << "texels beside the voids lit otherwise than on the filled heights";
}

TEST(Lightmap, RejectsBadParameters) {
  const LightingGeometry g = geometryOf(Heightfield(8, 8, 1, 1));
  InlineExecutor ex;
  LightingParams p;
  p.albedo = {1.5f, 0, 0};
  EXPECT_THROW(relight(g, p, ex), InvalidInput);
  p = {};
  p.sun_elevation = radians(95);
  EXPECT_THROW(relight(g, p, ex), InvalidInput);
  p = {};
  p.sun_radius = 0;
  EXPECT_THROW(relight(g, p, ex), InvalidInput);
  EXPECT_THROW(interreflectionFromName("bounce"), InvalidInput);
}

// sRGB reference values from IEC 61966-2-1: linear 0.5 -> 0.7354 (188 of 255), 0.0031308
// -> 0.04045; non-finite (voids) -> 0.
TEST(Srgb, TransferFunctionAndEncoding) {
  EXPECT_NEAR(linearToSrgb(0.5f), 0.7354f, 1e-4f);
  EXPECT_NEAR(linearToSrgb(0.0031308f), 0.04045f, 1e-4f);
  const std::vector<Rgb> v = {{0, 0.5f, 1}, {NAN, 4, -1}};
  const auto bytes = encodeSrgb8(v, 1.0);
  EXPECT_EQ(bytes, (std::vector<std::uint8_t>{0, 188, 255, 0, 255, 0}));
  EXPECT_EQ(encodeSrgb8(v, 0.5)[2], 188);
}

}  // namespace
}  // namespace terralux::test
