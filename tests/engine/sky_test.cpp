#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/sky.h"

namespace terralux {
namespace {

// A horizontal receiver under a constant horizon h: SVF = cos^2 h (closed form, exact per
// sector for any D).
TEST(SkyViewFactor, ConstantHorizonIsCosSquared) {
  const Vec3 up{0, 0, 1};
  for (int d : {4, 16, 37}) {
    for (double hDeg : {0.0, 10.0, 45.0, 80.0}) {
      const std::vector<float> h(d, static_cast<float>(radians(hDeg)));
      const double c = std::cos(radians(hDeg));
      EXPECT_NEAR(skyViewFactor(up, h, 1, d), c * c, 1e-6) << d << " " << hDeg;
    }
  }
}

// Tables against closed forms for the sun-independent skies on an open horizontal surface:
// uniform L gives pi L; CIE overcast Lz (1 + 2 sin e) / 3 gives 7 pi Lz / 9.
TEST(SkySectorTable, OpenGroundMatchesClosedForms) {
  const std::vector<float> open(16, 0.0f);
  SkyParams p;
  p.model = SkyModelKind::kUniform;
  p.uniform_radiance = {10, 20, 30};
  const Rgb u = SkySectorTable(Sky(p), 16).irradiance({0, 0, 1}, open, 1);
  EXPECT_NEAR(u.r, kPi * 10, 1e-3);
  EXPECT_NEAR(u.b, kPi * 30, 1e-3);
  p.model = SkyModelKind::kOvercast;
  p.overcast_zenith_radiance = 50;
  const Rgb o = SkySectorTable(Sky(p), 16).irradiance({0, 0, 1}, open, 1);
  EXPECT_NEAR(o.g, 7 * kPi * 50 / 9, 1e-2);
}

// For random normals and horizons: uniform-sky irradiance never exceeds pi L, equals
// pi L SVF, and SVF stays in [0, 1].
TEST(SkySectorTable, UniformSkyIsPiLTimesSkyViewFactor) {
  SkyParams p;
  p.model = SkyModelKind::kUniform;
  p.uniform_radiance = {7, 7, 7};
  const int d = 16;
  const SkySectorTable table(Sky(p), d);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int trial = 0; trial < 2000; ++trial) {
    const double slope = radians(80) * unit(rng), aspect = 2 * kPi * unit(rng);
    const Vec3 n{static_cast<float>(std::sin(slope) * std::sin(aspect)),
                 static_cast<float>(std::sin(slope) * std::cos(aspect)),
                 static_cast<float>(std::cos(slope))};
    std::vector<float> h(d);
    for (int k = 0; k < d; ++k) {
      const double az = 2 * kPi * k / d;
      const double t = std::atan(-(n.x * std::sin(az) + n.y * std::cos(az)) / n.z);
      h[k] = static_cast<float>(std::max({t, 0.0, radians(70) * unit(rng) * unit(rng)}));
    }
    const float svf = skyViewFactor(n, h, 1, d);
    const Rgb e = table.irradiance(n, h, 1);
    ASSERT_GE(svf, 0.0f);
    ASSERT_LE(svf, 1.0f);
    EXPECT_LE(e.g, kPi * 7 * (1 + 1e-5));
    EXPECT_NEAR(e.g, kPi * 7 * svf, 2e-3 * kPi * 7);
  }
}

// Preetham's clear sky: positive everywhere, brightest around the sun, blue at the zenith
// when the sun is high, and brighter overall with a higher sun.
TEST(ClearSky, ShapeAndColour) {
  SkyParams p;
  p.model = SkyModelKind::kClear;
  p.turbidity = 3;
  p.sun_azimuth = radians(180);
  p.sun_elevation = radians(40);
  const Sky sky(p);
  const Rgb nearSun = sky.radiance(radians(180), radians(45));
  const Rgb opposite = sky.radiance(radians(0), radians(45));
  const Rgb zenith = sky.radiance(0, radians(90));
  EXPECT_GT(nearSun.g, 2 * opposite.g);
  EXPECT_GT(zenith.b, zenith.r);
  for (int a = 0; a < 360; a += 15)
    for (int e = 0; e <= 90; e += 5) {
      const Rgb l = sky.radiance(radians(a), radians(e));
      ASSERT_TRUE(std::isfinite(l.r) && std::isfinite(l.g) && std::isfinite(l.b));
      EXPECT_GE(l.r, 0);
      EXPECT_GE(l.b, 0);
    }
  const std::vector<float> open(16, 0.0f);
  SkyParams low = p;
  low.sun_elevation = radians(10);
  const float eHigh = SkySectorTable(sky, 16).irradiance({0, 0, 1}, open, 1).g;
  const float eLow = SkySectorTable(Sky(low), 16).irradiance({0, 0, 1}, open, 1).g;
  EXPECT_GT(eHigh, eLow);
  // Diffuse horizontal irradiance of a clear sky at 40 degrees: tens to a few hundred W/m^2.
  EXPECT_GT(eHigh, 40);
  EXPECT_LT(eHigh, 300);
}

// Sun below the horizon: the clear sky fades through twilight to dark, never NaN.
TEST(ClearSky, FadesOutBelowTheHorizon) {
  SkyParams p;
  p.sun_elevation = radians(-10);
  const Sky sky(p);
  const Rgb l = sky.radiance(0, radians(30));
  EXPECT_EQ(l.g, 0.0f);
  p.sun_elevation = radians(-3);
  EXPECT_GT(Sky(p).radiance(0, radians(30)).g, 0.0f);
}

TEST(SkyParams, RejectsBadValues) {
  SkyParams p;
  p.turbidity = 0.5;
  EXPECT_THROW(Sky{p}, InvalidInput);
  p.turbidity = 3;
  p.uniform_radiance = {-1, 0, 0};
  EXPECT_THROW(Sky{p}, InvalidInput);
  EXPECT_THROW(skyModelFromName("cloudy"), InvalidInput);
}

}  // namespace
}  // namespace terralux
