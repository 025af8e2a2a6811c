#include <gtest/gtest.h>

#include <cmath>

#include "engine/sun.h"

namespace terralux {
namespace {

// DESIGN.md: lit, half lit and shadowed at e = h + r, h, h - r.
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

// Kasten and Young 1989: air mass 1 at the zenith, 2.0 at 60 degrees zenith (1/cos would give
// 2.0; refraction-free), about 38 at the horizon.
TEST(AirMass, KastenYoungValues) {
  EXPECT_NEAR(airMass(radians(90)), 1.0, 1e-3);
  EXPECT_NEAR(airMass(radians(30)), 1.995, 0.01);
  EXPECT_NEAR(airMass(0), 37.9, 0.5);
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
