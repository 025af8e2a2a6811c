// Fast methods against the ground truth on a fractal terrain.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/horizon.h"
#include "engine/terrain_generator.h"
#include "scenes.h"

namespace terralux::test {
namespace {

struct ErrorStats {
  double mean = 0, p99 = 0, max = 0;
};

// Errors (degrees) of a method's horizons against referenceHorizon at every 8th texel.
ErrorStats compareToReference(const Heightfield& f, const HorizonField& h,
                              const HorizonOptions& o) {
  std::vector<double> err;
  for (int r = 4; r < f.height() - 4; r += 8)
    for (int c = 4; c < f.width() - 4; c += 8)
      for (int k = 0; k < h.directions(); ++k) {
        const double ref = referenceHorizon(f, c, r, h.azimuth(k), o);
        err.push_back(degrees(std::fabs(h.at(k, c, r) - ref)));
      }
  std::sort(err.begin(), err.end());
  ErrorStats s;
  for (double e : err) s.mean += e;
  s.mean /= err.size();
  s.p99 = err[static_cast<std::size_t>(0.99 * (err.size() - 1))];
  s.max = err.back();
  return s;
}

// sweep against reference on a 512 x 512 fractal, 16 directions, full distance.
// Required: mean absolute error < 0.05 degrees, 99th percentile < 0.5 degrees.
TEST(HorizonAccuracy, SweepMatchesReferenceOnFractalTerrain) {
  TerrainSpec spec;
  spec.width = spec.height = 512;
  spec.seed = 7;
  const Heightfield f = generateTerrain(spec);
  ThreadPool pool;
  HorizonOptions o;
  const HorizonField h = makeHorizonMethod("sweep")->compute(f, o, pool);
  const ErrorStats s = compareToReference(f, h, o);
  RecordProperty("mean_deg", std::to_string(s.mean));
  RecordProperty("p99_deg", std::to_string(s.p99));
  std::printf("sweep vs reference: mean %.4f p99 %.4f max %.4f degrees\n", s.mean, s.p99, s.max);
  EXPECT_LT(s.mean, 0.05);
  EXPECT_LT(s.p99, 0.5);
}

// The edge tests' fractal: not square, so that rows and columns end differently.
Heightfield edgeFractal() {
  TerrainSpec spec;
  spec.width = 160;
  spec.height = 120;
  spec.seed = 12;
  return generateTerrain(spec);
}

// The texels of the outermost rows and columns, whose rays run into the terrain, are as close
// to the reference as the interior's: an edge row's texel lies between a line inside and one
// within a cell outside the grid, which takes the edge row's height (as a viewpoint only, not
// a point of the hull). Without that line it had the inside line's slope alone, a whole
// blend's worth off: p99 1.12 degrees on this fractal, 2.7 times the interior's 0.41; then
// 0.50, 1.22 times; with the 16-step march 0.28 against 0.24.
TEST(HorizonAccuracy, SweepEdgeTexelsMatchReferenceAsTheInteriorDoes) {
  const Heightfield f = edgeFractal();
  ThreadPool pool;
  HorizonOptions o;
  const HorizonField h = makeHorizonMethod("sweep")->compute(f, o, pool);
  std::vector<double> edge, inside;
  for (int r = 0; r < f.height(); ++r)
    for (int c = 0; c < f.width(); ++c) {
      const bool onEdge = r == 0 || c == 0 || r == f.height() - 1 || c == f.width() - 1;
      if (!onEdge && (r % 3 != 0 || c % 3 != 0)) continue;
      for (int k = 0; k < h.directions(); ++k) {
        const double ref = referenceHorizon(f, c, r, h.azimuth(k), o);
        (onEdge ? edge : inside).push_back(degrees(std::fabs(h.at(k, c, r) - ref)));
      }
    }
  auto p99 = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(0.99 * (v.size() - 1))];
  };
  const double e = p99(edge), i = p99(inside);
  std::printf("sweep vs reference, p99: edge texels %.4f, interior %.4f degrees\n", e, i);
  EXPECT_LT(e, 1.5 * i);
}

// A ray that leaves the grid has seen all it can; the lines beside it may run on inside the
// grid and see farther, and blending them in put such texels tens of degrees above the
// reference (21 degrees on N46E008 at 40 directions, where the known edge errors were). So
// a ray that leaves within the march takes no far field, and rows whose rays leave sideways
// within kSweepEdgeSteps march to the edge. This fractal at 40 directions: within 3 cells
// of the edge max 22.4 and p99.9 6.6 degrees before either, now 1.8 and 0.80; 3 to 24 cells
// in, max 8.7 and p99.9 0.91 without the march to the edge, now 2.3 and 0.49.
TEST(HorizonAccuracy, SweepRaysLeavingTheGridSeeOnlyWhatTheyCross) {
  const Heightfield f = edgeFractal();
  ThreadPool pool;
  HorizonOptions o;
  o.directions = 40;
  const HorizonField h = makeHorizonMethod("sweep")->compute(f, o, pool);
  std::vector<double> edge, ring;  // within 3 cells of the edge; 3 to 24 cells in
  for (int r = 0; r < f.height(); ++r)
    for (int c = 0; c < f.width(); ++c) {
      const int in = std::min({r, c, f.height() - 1 - r, f.width() - 1 - c});
      if (in >= 24) continue;
      for (int k = 0; k < h.directions(); ++k)
        (in < 3 ? edge : ring)
            .push_back(
                degrees(std::fabs(h.at(k, c, r) - referenceHorizon(f, c, r, h.azimuth(k), o))));
    }
  auto tail = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return std::pair{v[static_cast<std::size_t>(0.999 * (v.size() - 1))], v.back()};
  };
  const auto [edgeP999, edgeMax] = tail(edge);
  const auto [ringP999, ringMax] = tail(ring);
  std::printf(
      "sweep vs reference, p99.9 and max: within 3 cells of the edge %.4f, %.4f; 3 to 24 "
      "cells in %.4f, %.4f degrees\n",
      edgeP999, edgeMax, ringP999, ringMax);
  EXPECT_LT(edgeMax, 3.0);
  EXPECT_LT(edgeP999, 1.5);
  EXPECT_LT(ringMax, 4.0);
  EXPECT_LT(ringP999, 0.7);
}

// With curvature on the sweep's transform must agree with the reference's exact drop.
TEST(HorizonAccuracy, SweepMatchesReferenceWithCurvature) {
  TerrainSpec spec;
  spec.width = spec.height = 256;
  spec.cell_size = 200;  // 51 km across: the drop reaches 200 m
  spec.feature_size = 30000;
  spec.seed = 3;
  const Heightfield f = generateTerrain(spec);
  ThreadPool pool;
  HorizonOptions o;
  o.curvature = true;
  const HorizonField h = makeHorizonMethod("sweep")->compute(f, o, pool);
  const ErrorStats s = compareToReference(f, h, o);
  std::printf("sweep vs reference, curved: mean %.4f p99 %.4f degrees\n", s.mean, s.p99);
  EXPECT_LT(s.mean, 0.05);
  EXPECT_LT(s.p99, 0.5);
}

// scan with the same short distance as the reference agrees with it; the seed's short
// directions are scans. scan samples the grid crossings only, the reference also the cell
// interiors (where the bilinear surface bulges), hence a looser bound than sweep's.
TEST(HorizonAccuracy, ScanMatchesReferenceAtTheSameDistance) {
  TerrainSpec spec;
  spec.width = spec.height = 256;
  spec.seed = 7;
  const Heightfield f = generateTerrain(spec);
  InlineExecutor ex;
  HorizonOptions o;
  o.max_distance = 20 * spec.cell_size;
  const HorizonField h = makeHorizonMethod("scan")->compute(f, o, ex);
  const ErrorStats s = compareToReference(f, h, o);
  std::printf("scan vs reference (600 m): mean %.4f p99 %.4f degrees\n", s.mean, s.p99);
  EXPECT_LT(s.mean, 0.1);
  EXPECT_LT(s.p99, 1.0);
}

}  // namespace
}  // namespace terralux::test
