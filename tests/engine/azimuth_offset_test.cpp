// Horizons swept at an azimuth offset (HorizonOptions::azimuth_offset: a projected terrain's
// directions turned to true azimuths) are read at their own azimuths by everything that looks
// a direction up: the sun's horizon between two directions, HorizonField::interpolated.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/lightmap.h"
#include "engine/sun.h"

namespace terralux {
namespace {

// Plane k holds k degrees everywhere; the sun exactly on direction 3 at 3 degrees elevation
// has half its disc above that horizon (closed form: V = 1/2 when the centre is on it). Read
// from direction 0 at azimuth 0 instead, direction 3 would be 2.8 degrees away and the sun's
// horizon a blend of planes 2 and 3 (V = 0.79).
TEST(AzimuthOffset, SunAndInterpolationReadTheDirectionsWhereTheyAre) {
  const double offset = radians(-2.8), step = 2 * kPi / 16;
  Heightfield f(8, 8, 30, 30);
  HorizonField h(16, 8, 8, offset);
  for (int k = 0; k < 16; ++k) std::fill_n(h.plane(k).data(), h.texels(), radians(k));
  EXPECT_NEAR(h.interpolated(offset + 3 * step, 10), radians(3), 1e-6);
  EXPECT_NEAR(h.interpolated(offset + 3.5 * step, 10), radians(3.5), 1e-6);
  ThreadPool pool(1);
  const LightingGeometry g(f, std::move(h), pool);
  const auto v = sunVisibility(g, offset + 3 * step, radians(3), kSunAngularRadius, pool);
  for (float x : v) ASSERT_NEAR(x, 0.5, 1e-3);
}

}  // namespace
}  // namespace terralux
