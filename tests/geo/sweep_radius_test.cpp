// sweep with a max distance against reference with the same one: an analytic wall scene where
// the radius decides what is seen, a fractal and a real DEM crop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "dem_path.h"
#include "engine/horizon.h"
#include "engine/horizon_methods.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"

namespace terralux {
namespace {

HorizonField sweep(const Heightfield& f, const HorizonOptions& o) {
  ThreadPool pool(2);
  return makeHorizonMethod("sweep")->compute(f, o, pool);
}

struct Errors {
  double mean = 0, p99 = 0, max = 0;  // radians
};

// |sweep - reference| at every `stride`-th texel (both ways) and every direction.
Errors againstReference(const Heightfield& f, const HorizonField& h, const HorizonOptions& o,
                        int stride) {
  std::vector<double> e;
  for (int r = stride / 2; r < f.height(); r += stride)
    for (int c = stride / 2; c < f.width(); c += stride)
      for (int k = 0; k < h.directions(); ++k)
        e.push_back(std::fabs(h.at(k, c, r) - referenceHorizon(f, c, r, h.azimuth(k), o)));
  std::sort(e.begin(), e.end());
  Errors s;
  for (double v : e) s.mean += v;
  s.mean /= static_cast<double>(e.size());
  s.p99 = e[static_cast<std::size_t>(0.99 * static_cast<double>(e.size() - 1))];
  s.max = e.back();
  return s;
}

// Flat ground with a 100 m wall across the whole field at x = 1500 to 1520 m (10 m cells):
// a texel sees the wall iff it lies within the radius along its ray. The wall runs along the
// grid's columns, so in the x-major directions (lines one row apart) the two lines a texel is
// blended from see what its own ray sees, and the sweep matches the reference to fastAtan's
// 1.2e-5 rad plus float rounding: 2e-5 rad. Left out, as for the unlimited sweep: texels
// within 10 cells of the wall (the near field's blend of two lines' views of its edge) and
// rays that leave the grid before the wall (the lines either side of the texel leave it
// elsewhere); and rays whose cut at the radius falls on the wall's face: the sweep takes the
// face's height at the cut (linear between the line's vertices either side), the reference
// its last sub-step before it (2.5 m steps from the first crossing, not aligned to the
// radius: up to 25 m lower on this face). Radii: one inside the near field (the texel's own
// ray alone), two through the blocked window, one longer than the field (no limit).
// 24 directions: axis, diagonal and between.
TEST(SweepRadius, EqualsReferenceWithTheSameRadiusOnAWall) {
  const int w = 200, h = 60;
  std::vector<float> z(static_cast<std::size_t>(w) * h, 0.0f);
  for (int r = 0; r < h; ++r)
    for (int c = 150; c <= 152; ++c) z[static_cast<std::size_t>(r) * w + c] = 100;
  const Heightfield f(w, h, 10, 10, std::move(z));
  for (double radius : {45.0, 300.0, 870.0, 5000.0}) {
    HorizonOptions o;
    o.directions = 24;
    o.max_distance = radius;
    const HorizonField limited = sweep(f, o);
    double worst = 0;
    std::size_t compared = 0;
    for (int k = 0; k < o.directions; ++k) {
      double vx, vy;
      detail::gridDirection(f, limited.azimuth(k), vx, vy);
      if (std::fabs(vx) < std::fabs(vy)) continue;  // lines displaced across the wall's edge
      for (int r = 1; r < h - 1; ++r)
        for (int c = 0; c < 140; ++c) {
          if (vx > 0) {
            const double rowAtWall = r + vy / vx * (153 - c);
            if (rowAtWall < 1 || rowAtWall > h - 2) continue;
            const double xAtCut = c + vx * radius;
            if (xAtCut > 148.9 && xAtCut < 150.1) continue;  // the cut on the wall's face
          }
          ++compared;
          worst = std::max(worst, std::fabs(limited.at(k, c, r) -
                                            referenceHorizon(f, c, r, limited.azimuth(k), o)));
        }
    }
    EXPECT_GT(compared, 40000u);
    EXPECT_LT(worst, 2e-5) << "radius " << radius;
    // The radius matters here: looking east (direction 6), beyond the wall's reach the
    // horizon is the flat ground's, 0; within it, the wall's.
    const int cells = static_cast<int>(radius / 10);
    if (radius < 1500) {
      EXPECT_NEAR(limited.at(6, 150 - cells - 3, 30), 0, 2e-5) << "radius " << radius;
    }
    EXPECT_GT(limited.at(6, 150 - std::min(100, cells - 2), 30), 0.05) << "radius " << radius;
  }
}

// On relief the sweep's far field is the blend of two lines, not the texel's own ray, and it
// errs against the reference with or without a radius; the radius may add the cut's error
// (linear between two vertices of the line, where the surface is a parabola): the limited
// sweep's mean and 99th percentile error against the limited reference stay within 1.3 times
// the unlimited sweep's against the unlimited reference, on the same texels (measured 1.07
// and 1.05 on the fractal, now that the reference samples the cut too).
void expectLikeTheUnlimitedSweep(const Heightfield& f, double radius, const char* what) {
  HorizonOptions unlimited, limited;
  limited.max_distance = radius;
  const Errors u = againstReference(f, sweep(f, unlimited), unlimited, 5);
  const Errors l = againstReference(f, sweep(f, limited), limited, 5);
  std::printf("%s: unlimited mean %.4f p99 %.4f, radius %.0f m mean %.4f p99 %.4f degrees\n",
              what, degrees(u.mean), degrees(u.p99), radius, degrees(l.mean), degrees(l.p99));
  EXPECT_LT(l.mean, 1.3 * u.mean) << what;
  EXPECT_LT(l.p99, 1.3 * u.p99) << what;
}

TEST(SweepRadius, MatchesReferenceWithTheSameRadiusOnAFractal) {
  TerrainSpec spec;
  spec.width = spec.height = 256;
  spec.seed = 7;
  const Heightfield f = generateTerrain(spec);
  expectLikeTheUnlimitedSweep(f, 1500, "fractal");
}

TEST(SweepRadius, MatchesReferenceWithTheSameRadiusOnARealDem) {
  const auto path = test::requireDem("bigtujunga_utm11_30m.tif");
  if (path.empty()) return;
  const geo::Terrain t = geo::readTerrain(path.string());
  expectLikeTheUnlimitedSweep(t.field.crop(400, 150, 300, 300), 3000, "bigtujunga crop");
}

}  // namespace
}  // namespace terralux
