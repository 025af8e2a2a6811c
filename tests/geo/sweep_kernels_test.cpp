// The sweep's builds of its kernels (portable, AVX2, and the finish in AVX-512: horizon_sweep.cpp,
// sweep_near_field.cpp) give the same bits, on analytic scenes and on a real DEM, with and
// without curvature and a radius.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "dem_path.h"
#include "engine/executor.h"
#include "engine/horizon.h"
#include "engine/horizon_methods.h"
#include "geo/raster_io.h"

namespace terralux {
namespace {

template <class F>
Heightfield field(int w, int h, double cell, F&& height) {
  std::vector<float> z(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      z[static_cast<std::size_t>(r) * w + c] = static_cast<float>(height(c * cell, r * cell));
  return Heightfield(w, h, cell, cell, std::move(z));
}

// Sweep horizons with the kernels given; the default kernels are put back after.
HorizonField sweepWith(detail::SweepKernels k, const Heightfield& f, const HorizonOptions& o) {
  detail::useSweepKernels(k);
  ThreadPool pool(2);
  HorizonField h = makeHorizonMethod("sweep")->compute(f, o, pool);
  detail::useSweepKernels(detail::SweepKernels::kBest);
  return h;
}

// Number of values whose bits differ (NaN voids compare by bits too).
std::size_t differing(const HorizonField& a, const HorizonField& b) {
  std::size_t n = 0;
  for (int k = 0; k < a.directions(); ++k)
    for (std::size_t i = 0; i < a.texels(); ++i)
      n += std::memcmp(&a.plane(k)[i], &b.plane(k)[i], sizeof(float)) != 0;
  return n;
}

// The builds other than the portable one that this CPU runs: the best (with the AVX-512
// finish where there is AVX-512) and, where that differs from it, AVX2 alone.
std::vector<detail::SweepKernels> wideBuilds() {
  if (detail::sweepKernelsAreAvx512())
    return {detail::SweepKernels::kBest, detail::SweepKernels::kAvx2};
  return {detail::SweepKernels::kBest};
}

const char* nameOf(detail::SweepKernels k) {
  return k == detail::SweepKernels::kAvx2 ? "AVX2" : "best";
}

void expectSameBits(const Heightfield& f, HorizonOptions o, const std::string& what) {
  if (!detail::sweepKernelsAreAvx2()) GTEST_SKIP() << "no AVX2 on this CPU: one build only";
  for (double radius : {std::numeric_limits<double>::infinity(), 1500.0, 55.0})
    for (bool curvature : {false, true}) {
      o.curvature = curvature;
      o.max_distance = radius;
      const HorizonField portable = sweepWith(detail::SweepKernels::kPortable, f, o);
      for (detail::SweepKernels k : wideBuilds())
        EXPECT_EQ(differing(sweepWith(k, f, o), portable), 0u)
            << what << ", " << nameOf(k) << " kernels, curvature " << curvature << ", radius "
            << radius;
    }
}

TEST(SweepKernels, Avx2AndPortableAgreeBitForBitOnAnalyticScenes) {
  HorizonOptions o;
  o.directions = 24;  // axis, diagonal and in-between azimuths, every layout
  expectSameBits(field(97, 61, 10, [](double x, double y) {
                   return 300 * std::sin(x / 170) * std::cos(y / 110) + 0.2 * x;
                 }),
                 o, "sines");
  expectSameBits(field(80, 80, 25, [](double x, double y) {
                   return std::max(0.0, 900 - std::hypot(x - 1000, y - 1000));
                 }),
                 o, "cone");
}

// The four-lane walks take four neighbouring lines at once, so grids of one to a few rows or
// columns put every lane but one off the grid or beside its edge.
TEST(SweepKernels, Avx2AndPortableAgreeBitForBitOnGridsOfAFewRowsOrColumns) {
  HorizonOptions o;
  o.directions = 24;
  auto rough = [](double x, double y) {
    return 40 * std::sin(x / 13 + 0.7) * std::cos(y / 9) + 0.3 * std::fabs(x - y);
  };
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{
           {1, 9}, {9, 1}, {2, 2}, {2, 11}, {11, 3}, {5, 5}, {3, 40}, {40, 4}})
    expectSameBits(field(w, h, 10, rough), o, std::to_string(w) + " x " + std::to_string(h));
}

// An edit's update sweeps only the texels that can see the changed samples, over the lines
// that pass near them: the four-lane walk then starts and ends inside the grid.
TEST(SweepKernels, Avx2AndPortableAgreeBitForBitOnAnEditsUpdate) {
  if (!detail::sweepKernelsAreAvx2()) GTEST_SKIP() << "no AVX2 on this CPU: one build only";
  const Heightfield f = field(90, 70, 10, [](double x, double y) {
    return 200 * std::sin(x / 90) * std::cos(y / 60) + 0.4 * y;
  });
  std::vector<double> azimuths;
  for (int k = 0; k < 24; ++k) azimuths.push_back(2 * M_PI * k / 24);
  auto update = [&](detail::SweepKernels k) {
    std::vector<std::vector<float>> planes(azimuths.size(), std::vector<float>(f.size(), 7.0f));
    std::vector<std::span<float>> out(planes.begin(), planes.end());
    detail::useSweepKernels(k);
    ThreadPool pool(2);
    const std::size_t n =
        detail::sweepDirectionsSeeing(f, azimuths, 1e-7, out, SampleRect{30, 20, 41, 29}, pool);
    detail::useSweepKernels(detail::SweepKernels::kBest);
    return std::pair{n, planes};
  };
  const auto [nPortable, portable] = update(detail::SweepKernels::kPortable);
  for (detail::SweepKernels build : wideBuilds()) {
    const auto [nWide, wide] = update(build);
    EXPECT_EQ(nWide, nPortable);
    EXPECT_GT(nWide, 0u);
    EXPECT_LT(nWide, f.size() * azimuths.size());  // an update, not the whole sweep
    for (std::size_t k = 0; k < azimuths.size(); ++k)
      EXPECT_EQ(std::memcmp(wide[k].data(), portable[k].data(), f.size() * sizeof(float)), 0)
          << nameOf(build) << " kernels, azimuth " << k;
  }
}

TEST(SweepKernels, Avx2AndPortableAgreeBitForBitOnARealDem) {
  const auto path = test::requireDem("bigtujunga_utm11_30m.tif");
  if (path.empty()) return;
  const geo::Terrain t = geo::readTerrain(path.string());
  HorizonOptions o;
  expectSameBits(t.field.crop(300, 100, 400, 300), o, "bigtujunga crop");
}

}  // namespace
}  // namespace terralux
