#include "engine/east_west_wrap.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "globe_terrain.h"

namespace terralux {
namespace {

using test::kGlobeHeight;
using test::kGlobeWidth;

TEST(EastWestWrap, PaddingRepeatsTheOtherSideAndCropUndoesIt) {
  std::vector<float> z(5 * 2);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = static_cast<float>(i);
  Heightfield f(5, 2, 10, 10, z);
  f.setVoid(4, 1);
  const Heightfield p = wrapColumns(f, 2);
  ASSERT_EQ(p.width(), 9);
  EXPECT_EQ(p.at(0, 0), f.at(3, 0));  // two west of column 0: column 3
  EXPECT_EQ(p.at(1, 1), f.at(4, 1));
  EXPECT_TRUE(p.isVoid(1, 1));
  EXPECT_EQ(p.at(7, 0), f.at(0, 0));  // east of column 4: column 0
  EXPECT_EQ(p.at(8, 1), f.at(1, 1));
  HorizonField h(2, 9, 2, 0.25);
  for (int k = 0; k < 2; ++k)
    for (std::size_t i = 0; i < h.texels(); ++i) h.plane(k)[i] = static_cast<float>(k * 100 + i);
  const HorizonField c = cropColumns(h, 2, 5);
  EXPECT_EQ(c.at(1, 0, 1), h.at(1, 2, 1));
  EXPECT_EQ(c.azimuth(1), h.azimuth(1));
  const HorizonField back = wrapColumns(c, 2);
  for (int col = 0; col < 9; ++col) EXPECT_EQ(back.at(0, col, 0), h.at(0, 2 + (col + 3) % 5, 0));
  EXPECT_THROW(wrapColumns(f, 6), InvalidInput);
}

TEST(EastWestWrap, ReachIsTheSearchDistanceOrTheCurvatureBound) {
  Heightfield f(100, 10, 1000, 1000);
  f.set(3, 3, 2000);
  HorizonOptions o;
  o.curvature = true;
  EXPECT_NEAR(horizonReach(f, o), std::sqrt(20 * o.effectiveRadius() * 2000), 1);
  EXPECT_EQ(wrapMargin(f, o), 100);  // 541 km is more than the field's 100 km: all of it
  o.max_distance = 20000;
  EXPECT_EQ(horizonReach(f, o), 20000);
  EXPECT_EQ(wrapMargin(f, o), 21);
  o.max_distance = INFINITY;
  o.curvature = false;
  EXPECT_EQ(wrapMargin(f, o), 100);
}

// The globe of globe_terrain.h at one metric cell size (as the server's in-memory levels take
// it): horizons of the columns either side of the antimeridian equal those of the same columns
// of the globe turned by 180 degrees, where they lie in the middle of the raster. Rays end at
// 300 km (27 columns), so the turned globe's middle is computed on a crop of 200 columns
// around it, and the unwrapped seam on a crop of the east edge (cheap under ASan).
TEST(EastWestWrap, HorizonsAcrossTheAntimeridianAreThoseOfTheTurnedGlobe) {
  const double dx = 11132, dy = 11057;  // 0.1 degree at the equator, metres
  const Heightfield globe(kGlobeWidth, kGlobeHeight, dx, dy, test::globeHeights());
  Heightfield turned(200, kGlobeHeight, dx, dy);
  for (int r = 0; r < kGlobeHeight; ++r)
    for (int c = 0; c < 200; ++c) turned.set(c, r, test::globeHeight(1700 + c, r, 1800));
  HorizonOptions o;
  o.directions = 4;
  o.curvature = true;
  o.max_distance = 300e3;
  const auto sweep = makeHorizonMethod("sweep");
  const EastWestWrap wrapped(*sweep);
  EXPECT_EQ(wrapped.name(), "sweep+wrap");
  ThreadPool pool(2);
  const auto t0 = std::chrono::steady_clock::now();
  const HorizonField seam = wrapped.compute(globe, o, pool);
  std::printf("wrapped sweep of the globe: %.2f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  const HorizonField middle = sweep->compute(turned, o, pool);
  const HorizonField unwrapped = sweep->compute(globe.crop(kGlobeWidth - 200, 0, 200, kGlobeHeight), o, pool);
  double worst = 0, seamMatters = 0;
  int compared = 0;
  for (int k = 0; k < o.directions; ++k)
    for (int r = 0; r < kGlobeHeight; ++r)
      for (int dc = -30; dc < 30; ++dc) {
        const int c = (dc + kGlobeWidth) % kGlobeWidth;
        const float a = seam.at(k, c, r), b = middle.at(k, 100 + dc, r);
        ASSERT_TRUE(std::isfinite(a)) << "direction " << k << " column " << c << " row " << r;
        worst = std::max(worst, std::fabs(double(a) - b));
        ++compared;
        if (dc < 0) seamMatters = std::max(seamMatters, std::fabs(double(a) - unwrapped.at(k, 200 + dc, r)));
      }
  std::printf("seam against the turned globe: largest difference %.3g rad over %d horizons; "
              "unwrapped, up to %.3g rad off\n", worst, compared, seamMatters);
  EXPECT_LT(worst, 1e-5);
  // Without the wrap the seam's texels looking across it see nothing there.
  EXPECT_GT(seamMatters, 0.05);
}

}  // namespace
}  // namespace terralux
