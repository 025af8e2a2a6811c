#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/lighting_geometry.h"
#include "engine/lightmap.h"
#include "engine/sun.h"

namespace terralux {
namespace {

// docs/design.md: lit, half lit and shadowed at e = h + r, h, h - r.
TEST(SunDisc, LitHalfAndShadowedAtTheEdges) {
  const double r = kSunAngularRadius;
  for (double h : {-0.1, 0.0, 0.3}) {
    EXPECT_DOUBLE_EQ(sunVisibleFraction(h + r, h, r), 1.0);
    EXPECT_NEAR(sunVisibleFraction(h, h, r), 0.5, 1e-12);
    EXPECT_DOUBLE_EQ(sunVisibleFraction(h - r, h, r), 0.0);
  }
}

TEST(SunDisc, MonotoneInElevationAndSymmetric) {
  const double r = radians(2), h = radians(10);
  double previous = -1;
  for (int i = -300; i <= 300; ++i) {
    const double e = h + i * r / 200;
    const double v = sunVisibleFraction(e, h, r);
    EXPECT_GE(v, previous);
    EXPECT_GE(v, 0);
    EXPECT_LE(v, 1);
    // The area above the edge plus the area below it is the whole disc.
    EXPECT_NEAR(v + sunVisibleFraction(2 * h - e, h, r), 1.0, 1e-12);
    previous = v;
  }
}

// The disc's visible fraction, written out here (docs/design.md, "Sun"): the area of a disc of
// radius 1 above a chord at height -x, over pi.
double discFraction(double x) {
  x = std::clamp(x, -1.0, 1.0);
  return 0.5 + (x * std::sqrt(1 - x * x) + std::asin(x)) / kPi;
}

// Flat ground under a horizon of `h` (radians) in every direction, set by hand so that it is
// known exactly (no horizon method involved).
LightingGeometry underConstantHorizon(float h) {
  const Heightfield flat(3, 3, 10, 10);
  HorizonField horizons(16, 3, 3);
  for (int k = 0; k < horizons.directions(); ++k)
    std::fill(horizons.plane(k).begin(), horizons.plane(k).end(), h);
  InlineExecutor ex;
  return LightingGeometry(flat, std::move(horizons), ex);
}

// The sun's visible fraction as relight() applies it: the centre texel's direct irradiance
// with shadows over the same without them.
double relitFraction(const LightingGeometry& g, double elevation, double radius) {
  InlineExecutor ex;
  LightingParams p;
  p.sky = false;
  p.interreflection = InterreflectionMode::kNone;
  p.sun_azimuth = radians(200);
  p.sun_elevation = elevation;
  p.sun_radius = radius;
  const double shadowed = relight(g, p, ex).irradiance[4].g;
  p.shadows = false;
  return shadowed / relight(g, p, ex).irradiance[4].g;
}

// relight() follows the disc's closed form at e = h - r, h - r/2, h, h + r/2, h + r, for the
// real sun and a larger artistic one (so that a radius other than the default must reach the
// shadow). A point sun gives 0 and 1 at h -/+ r/2, where the disc gives 0.1955 and 0.8045.
// Float irradiance: ratios good to 1e-6; allow 1e-4.
TEST(SunDisc, RelightFollowsTheDiscBehindAKnownHorizon) {
  const float h = static_cast<float>(radians(5));
  const LightingGeometry g = underConstantHorizon(h);
  for (double r : {kSunAngularRadius, radians(1.5)})
    for (double x : {-1.0, -0.5, 0.0, 0.5, 1.0})
      EXPECT_NEAR(relitFraction(g, h + x * r, r), discFraction(x), 1e-4)
          << "r " << degrees(r) << " deg, x " << x;
}

// The penumbra, from the first light to the full disc, spans 2 r in the sun's elevation
// (steps of r / 100; allow two of them). A point sun has none; a lightmap that ignored the
// requested radius would span the default 0.53 degrees, not 3.
TEST(SunDisc, PenumbraIsTwiceTheRadiusWide) {
  const float h = static_cast<float>(radians(5));
  const LightingGeometry g = underConstantHorizon(h);
  for (double r : {kSunAngularRadius, radians(1.5)}) {
    const double step = r / 100;
    double firstLight = NAN, fullDisc = NAN;
    for (int i = -150; i <= 150; ++i) {
      const double e = h + i * step, v = relitFraction(g, e, r);
      if (std::isnan(firstLight) && v > 0) firstLight = e;
      if (std::isnan(fullDisc) && v >= 1) fullDisc = e;
    }
    EXPECT_NEAR(fullDisc - firstLight, 2 * r, 2 * step) << "r " << degrees(r) << " deg";
  }
}

// Kasten and Young 1989: air mass 1 at the zenith, 2.0 at 60 degrees zenith (1/cos would give
// 2.0; refraction-free), about 38 at the horizon.
TEST(AirMass, KastenYoungValues) {
  EXPECT_NEAR(airMass(radians(90)), 1.0, 1e-3);
  EXPECT_NEAR(airMass(radians(30)), 1.995, 0.01);
  EXPECT_NEAR(airMass(0), 37.9, 0.5);
  // Below the horizon (sun.h): the value at 0, finite, at every elevation to the nadir; and
  // so the sun's light there is 0, never NaN (a sky table through the night sends it).
  for (const double deg : {-0.5, -6.0, -10.0, -45.0, -90.0}) {
    EXPECT_EQ(airMass(radians(deg)), airMass(0)) << deg;
    const Rgb dni = directNormalIrradiance(radians(deg), 3);
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(dni[c]) && dni[c] >= 0) << deg << " degrees";
  }
}

// Direct sunlight weakens towards the horizon, is redder there, and goes continuously to 0.
TEST(DirectNormalIrradiance, FallsWithAirMassAndVanishesBelowTheHorizon) {
  const Rgb high = directNormalIrradiance(radians(60), 3);
  const Rgb low = directNormalIrradiance(radians(5), 3);
  EXPECT_GT(high.g, low.g);
  EXPECT_LT(high.g, kSolarConstant);
  EXPECT_GT(high.g, 600);  // clear-sky DNI at high sun is 800-1000 W/m^2
  EXPECT_GT(low.r / low.b, high.r / high.b);
  EXPECT_EQ(directNormalIrradiance(radians(-1.5), 3).g, 0.0f);
  EXPECT_GT(directNormalIrradiance(radians(-0.5), 3).g, 0.0f);
  EXPECT_LT(directNormalIrradiance(radians(-0.5), 3).g, directNormalIrradiance(0, 3).g);
  EXPECT_GT(directNormalIrradiance(radians(45), 2).g, directNormalIrradiance(radians(45), 6).g);
}

// The seed's 256-entry normal table: the worst angle between a normal and its entry, over
// slopes up to 60 degrees, is below 9 degrees (measured 8.65, at the corners of the
// octahedral cells); up to 85 degrees also below 9 (measured 8.71).
TEST(NormalTable, WorstAngularErrorIsBounded) {
  const NormalTable table;
  const double worst60 = table.worstAngularError(radians(60));
  const double worst85 = table.worstAngularError(radians(85));
  std::printf("normal table worst error: %.2f deg (slopes <= 60), %.2f deg (<= 85)\n",
              degrees(worst60), degrees(worst85));
  EXPECT_LT(degrees(worst60), 9.0);
  EXPECT_LT(degrees(worst85), 9.0);
  // Flat ground maps to an entry close to straight up.
  EXPECT_GT(table.normal(table.index({0, 0, 1})).z, std::cos(radians(9)));
}

}  // namespace
}  // namespace terralux
