#include <gtest/gtest.h>

#include <cmath>

#include "engine/math.h"

namespace terralux {
namespace {

// fastAtan's documented bound: |error| < 1.2e-5 rad everywhere, exact at the infinities.
TEST(FastAtan, ErrorBelowStatedBound) {
  double worst = 0;
  for (int i = -200000; i <= 200000; ++i) {
    const double x = std::sinh(i * 1e-4);  // dense near 0, reaching +-1e8
    worst = std::max(worst, std::fabs(fastAtan(static_cast<float>(x)) - std::atan(x)));
  }
  EXPECT_LT(worst, 1.2e-5);
  EXPECT_FLOAT_EQ(fastAtan(INFINITY), static_cast<float>(kHalfPi));
  EXPECT_FLOAT_EQ(fastAtan(-INFINITY), static_cast<float>(-kHalfPi));
}

TEST(Angles, DirectionConvention) {
  // Azimuth clockwise from north: 90 degrees is east (+x).
  const Vec3 east = directionFromAngles(radians(90), 0);
  EXPECT_NEAR(east.x, 1, 1e-6);
  EXPECT_NEAR(east.y, 0, 1e-6);
  const Vec3 zenith = directionFromAngles(0, radians(90));
  EXPECT_NEAR(zenith.z, 1, 1e-6);
}

}  // namespace
}  // namespace terralux
