// The far field: tiles computed from a window around them plus coarse levels beyond, against
// the same method over the whole terrain (full resolution, full distance).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/far_field.h"
#include "engine/horizon.h"
#include "engine/terrain_generator.h"
#include "scenes.h"

namespace terralux::test {
namespace {

struct Errors {
  double mean = 0, p99 = 0;
};

Errors summarise(std::vector<double> e) {
  std::sort(e.begin(), e.end());
  Errors s;
  for (double v : e) s.mean += v;
  s.mean /= static_cast<double>(e.size());
  s.p99 = e[static_cast<std::size_t>(0.99 * static_cast<double>(e.size() - 1))];
  return s;
}

// Every 256-texel tile of a 1024 x 1024 fractal (30 m cells, 2.2 km relief) from a window
// `apron` texels wider on each side, with and without the far field, against the sweep over
// the whole terrain. Errors in degrees over all texels and 16 directions.
std::pair<Errors, Errors> tiledErrors(const Heightfield& f, int apron, bool curvature) {
  ThreadPool pool;
  HorizonOptions o;
  o.curvature = curvature;
  const auto sweep = makeHorizonMethod("sweep");
  const HorizonField whole = sweep->compute(f, o, pool);
  const HeightPyramid p(f);
  const int t = 256;
  std::vector<double> withFar, nearOnly;
  for (int ty = 0; ty < f.height() / t; ++ty)
    for (int tx = 0; tx < f.width() / t; ++tx) {
      const int x0 = std::max(0, tx * t - apron), y0 = std::max(0, ty * t - apron);
      const int x1 = std::min(f.width(), tx * t + t + apron);
      const int y1 = std::min(f.height(), ty * t + t + apron);
      const Heightfield near = f.crop(x0, y0, x1 - x0, y1 - y0);
      FarFieldOptions far;
      far.near_distance = apron * f.dx();
      const HorizonField h = nearAndFarHorizons(*sweep, near, tx * t - x0, ty * t - y0, t, t,
                                                x0, y0, 1, p.levels, far, o, pool);
      const HorizonField n = sweep->compute(near, o, pool);
      for (int k = 0; k < 16; ++k)
        for (int r = 0; r < t; r += 2)
          for (int c = (r / 2) % 2; c < t; c += 2) {  // every other texel, staggered
            const double truth = whole.at(k, tx * t + c, ty * t + r);
            withFar.push_back(degrees(std::fabs(h.at(k, c, r) - truth)));
            nearOnly.push_back(
                degrees(std::fabs(n.at(k, tx * t - x0 + c, ty * t - y0 + r) - truth)));
          }
    }
  return {summarise(withFar), summarise(nearOnly)};
}

Heightfield fractal() {
  TerrainSpec spec;
  spec.width = spec.height = 1024;
  spec.seed = 11;
  return generateTerrain(spec);
}

// Required: with a 64-texel window apron (1.9 km) the far field brings tiles within a mean of
// 0.1 degrees (p99 1 degree) of the whole-terrain horizons, at least 3 times closer than the
// window alone.
TEST(FarField, TilesFromWindowsAndCoarseLevelsMatchTheWholeTerrain) {
  const auto [far, near] = tiledErrors(fractal(), 64, false);
  std::printf("apron 64: with far field mean %.4f p99 %.4f; window only mean %.4f p99 %.4f\n",
              far.mean, far.p99, near.mean, near.p99);
  EXPECT_LT(far.mean, 0.1);
  EXPECT_LT(far.p99, 1.0);
  EXPECT_LT(far.mean * 3, near.mean);
}

// The earth's drop applies to the far field as well: with curvature on, on a terrain where
// the drop matters (100 km across), the same bounds.
TEST(FarField, CurvatureAppliesToTheFarField) {
  TerrainSpec spec;
  spec.width = spec.height = 512;
  spec.cell_size = 200;  // 100 km across: the drop reaches 800 m
  spec.feature_size = 30000;
  spec.seed = 5;
  const auto [far, near] = tiledErrors(generateTerrain(spec), 64, true);
  std::printf("curvature, apron 64: far mean %.4f p99 %.4f; window only mean %.4f\n", far.mean,
              far.p99, near.mean);
  EXPECT_LT(far.mean, 0.1);
  EXPECT_LT(far.p99, 1.0);
  EXPECT_LT(far.mean * 3, near.mean);
}

// A broad ridge (1000 m, 1.3 km wide) 9 km east of a flat tile, far outside its window: only
// the far field sees it, within 0.4 degrees of the reference over the whole terrain (its
// samples are distance / 32 apart, from levels that smooth the crest a little).
TEST(FarField, SeesADistantRidgeOutsideTheWindow) {
  const int n = 450;
  const double cell = 30;
  std::vector<float> heights(static_cast<std::size_t>(n) * n, 0.f);
  for (int r = 0; r < n; ++r)
    for (int c = 300; c < n; ++c)
      heights[static_cast<std::size_t>(r) * n + c] =
          static_cast<float>(1000 * std::exp(-std::pow((c - 360) / 22.0, 2)));
  const Heightfield f(n, n, cell, cell, heights);
  const HeightPyramid p(f);
  const Heightfield near = f.crop(0, 100, 100, 100);
  ThreadPool pool;
  HorizonOptions o;
  FarFieldOptions far;
  far.near_distance = 20 * cell;
  const HorizonField h = nearAndFarHorizons(*makeHorizonMethod("sweep"), near, 20, 20, 60, 60,
                                            0, 100, 1, p.levels, far, o, pool);
  for (int c : {0, 30, 59}) {
    const double truth = referenceHorizon(f, 20 + c, 150, h.azimuth(4), o);  // east
    EXPECT_GT(degrees(truth), 4.0);
    EXPECT_NEAR(degrees(h.at(4, c, 30)), degrees(truth), 0.4) << c;
    EXPECT_LT(h.at(12, c, 30), 0.001);  // nothing to the west
  }
}

// Curvature and refraction in the far field, against the closed form of curvedEarthSlope
// (R_eff = R / (1 - k) computed here, not by HorizonOptions): the slope 60 to 100 km away
// lies at atan(0.01), seen through levels of 0.2 to 1.6 km cells. Wrong drops move it by
// >= 4.7e-3 rad, refraction ignored by 6.1e-4 rad; the levels' smoothing and sampling of the
// slope err by 3e-7 (measured); allow 3e-5 rad.
TEST(FarField, CurvatureAndRefractionOnADistantSlope) {
  const double earthR = 6371000, cell = 100, tanA = 0.01, nearD = 60e3, farD = 100e3;
  for (double k : {0.0, 0.13}) {
    const double rEff = earthR / (1 - k);
    const Heightfield f = curvedEarthSlope(5, cell, tanA, nearD, farD, rEff);
    const HeightPyramid p(f);
    HorizonOptions o;
    o.curvature = true;
    o.refraction = k;
    o.earth_radius = earthR;
    FarFieldOptions far;
    far.near_distance = 30e3;
    // Column 0: every level, down to one column wide, still holds the observer's ray north.
    const double h = farHorizon(p.levels, 0, f.height() - 1, 0, 0, cell, cell, 1, far, o);
    EXPECT_NEAR(h, std::atan(tanA), 3e-5) << "k=" << k;
  }
}

// A level that closes east-west (HeightLevel::wrap): a ray leaving one side goes on from the
// other. A ridge by the east side, an observer by the west side looking west across the
// seam: the far horizon equals that of the field turned half a turn (where the ray crosses
// no side), whole or as a window running past the west side; without the wrap, nothing.
TEST(FarField, ARayLeavingAWrappingLevelGoesOnFromItsOtherSide) {
  constexpr int w = 256, h = 64;
  constexpr double cell = 100;
  const auto field = [&](int shift) {
    std::vector<float> z(static_cast<std::size_t>(w) * h);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        const int x = (c + shift) % w;
        z[static_cast<std::size_t>(r) * w + c] = x >= 240 && x < 244 ? 500.0f : 0.0f;
      }
    return Heightfield(w, h, cell, cell, std::move(z));
  };
  const Heightfield seam = field(0), turned = field(w / 2);
  // Columns -40 to 39 of the seam field: its last 40 columns, then its first 40.
  Heightfield window(80, h, cell, cell);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < 80; ++c) window.set(c, r, seam.at((c - 40 + w) % w, r));
  FarFieldOptions far;
  far.near_distance = 500;
  const HorizonOptions o;
  const double west = 1.5 * M_PI;
  const auto at = [&](const std::vector<HeightLevel>& levels, double col) {
    return farHorizon(levels, col, 32, 0, west, cell, cell, 1, far, o);
  };
  const double truth = at({{&turned, 1, 0, 0, w}}, 8 + w / 2);  // the ridge 21 to 24 cells west
  EXPECT_NEAR(degrees(truth), degrees(std::atan(500.0 / 2100)), 0.1);
  EXPECT_NEAR(at({{&seam, 1, 0, 0, w}}, 8), truth, 1e-12);
  EXPECT_NEAR(at({{&window, 1, -40, 0, w}}, 8), truth, 1e-12);
  EXPECT_NEAR(at({{&seam, 1}}, 8), 0, 1e-12);  // without the wrap: the flat ground only
}

}  // namespace
}  // namespace terralux::test
