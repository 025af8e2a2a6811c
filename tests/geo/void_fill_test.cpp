// Void filling (geo/void_fill.h): GDAL's inverse-distance fill, as gdal_fillnodata.py gives it,
// with voids beyond the search distance left as voids.
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "engine/errors.h"
#include "engine/terrain_generator.h"
#include "geo/void_fill.h"
#include "scratch_dir.h"
#include "test_rasters.h"

namespace terralux::geo {
namespace void_fill_test {

namespace fs = std::filesystem;
constexpr float kVoid = std::numeric_limits<float>::quiet_NaN();

// The demo terrain's heights with a few void blocks, one of them wide.
std::vector<float> holedTerrain(int n) {
  TerrainSpec spec;
  spec.width = spec.height = n;
  spec.seed = 3;
  const Heightfield f = generateTerrain(spec);
  std::vector<float> h(f.heights().begin(), f.heights().end());
  auto hole = [&](int c0, int r0, int w, int hh) {
    for (int r = r0; r < r0 + hh; ++r)
      for (int c = c0; c < c0 + w; ++c) h[static_cast<std::size_t>(r) * n + c] = kVoid;
  };
  hole(5, 7, 3, 2);
  hole(20, 30, 12, 9);
  hole(n - 4, 0, 4, 6);  // against two edges
  return h;
}

// gdal_fillnodata.py on the same heights written as a GeoTIFF (nodata -9999).
std::vector<float> filledByGdalsTool(const std::vector<float>& h, int n, double md, int si) {
  const fs::path dir = terralux::test::scratchDir("terralux-void-fill-");
  const fs::path in = dir / "in.tif", out = dir / "out.tif";
  terralux::test::writeRaster(in, n, n, h, {0, 30, 0, 0, 0, -30}, 0);
  fs::remove(out);
  const std::string cmd = "gdal_fillnodata.py -q -md " + std::to_string(md) + " -si " +
                          std::to_string(si) + " " + in.string() + " " + out.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::unique_ptr<GDALDataset> ds(GDALDataset::Open(out.c_str(), GDAL_OF_RASTER));
  std::vector<float> v(h.size());
  EXPECT_TRUE(ds);
  if (!ds) return v;
  GDALRasterBand* b = ds->GetRasterBand(1);
  EXPECT_EQ(b->RasterIO(GF_Read, 0, 0, n, n, v.data(), n, n, GDT_Float32, 0, 0), CE_None);
  for (float& x : v)
    if (x == -9999.0f) x = kVoid;
  return v;
}

TEST(VoidFill, EqualsGdalFillnodataWithTheSameParameters) {
  constexpr int n = 64;
  const std::vector<float> holed = holedTerrain(n);
  for (const auto& [md, si] : {std::pair{100.0, 0}, std::pair{4.0, 0}, std::pair{20.0, 2}}) {
    SCOPED_TRACE("md " + std::to_string(md) + " si " + std::to_string(si));
    std::vector<float> ours = holed;
    fillVoids(ours, n, n, {md, si});
    const std::vector<float> gdal = filledByGdalsTool(holed, n, md, si);
    int differing = 0;
    for (std::size_t i = 0; i < ours.size(); ++i) {
      const bool same = std::isnan(ours[i]) ? std::isnan(gdal[i]) : ours[i] == gdal[i];
      differing += !same;
    }
    EXPECT_EQ(differing, 0);
  }
}

TEST(VoidFill, KeepsValidSamplesAndFillsWithinTheirRange) {
  constexpr int n = 64;
  const std::vector<float> holed = holedTerrain(n);
  std::vector<float> h = holed;
  const std::int64_t filled = fillVoids(h, n, n, {100, 0});
  float lo = 1e30f, hi = -1e30f;
  std::int64_t voids = 0;
  for (float x : holed)
    if (std::isnan(x)) ++voids;
    else lo = std::min(lo, x), hi = std::max(hi, x);
  EXPECT_EQ(filled, voids);  // every void is within 100 samples of ground
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (!std::isnan(holed[i])) {
      EXPECT_EQ(h[i], holed[i]) << i;
      continue;
    }
    ASSERT_TRUE(std::isfinite(h[i])) << i;
    EXPECT_GE(h[i], lo);
    EXPECT_LE(h[i], hi);
  }
}

TEST(VoidFill, AConstantGroundFillsItsHolesWithItsHeight) {
  constexpr int n = 32;
  std::vector<float> h(n * n, 812.5f);
  for (int r = 10; r < 20; ++r)
    for (int c = 3; c < 9; ++c) h[r * n + c] = kVoid;
  h[0] = kVoid;
  EXPECT_EQ(fillVoids(h, n, n, {10, 3}), 61);
  for (float x : h) EXPECT_EQ(x, 812.5f);
}

TEST(VoidFill, VoidsBeyondTheSearchDistanceStayVoids) {
  constexpr int n = 40;
  // Ground only in the first 5 columns: with a search distance of 10 samples, columns up to
  // 14 are filled and the rest stay voids.
  std::vector<float> h(n * n, kVoid);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < 5; ++c) h[r * n + c] = 100.0f + r;
  const std::int64_t filled = fillVoids(h, n, n, {10, 0});
  for (int r = 0; r < n; ++r)
    for (int c = 5; c < n; ++c) {
      SCOPED_TRACE(std::to_string(c) + "," + std::to_string(r));
      if (c <= 14)
        EXPECT_TRUE(std::isfinite(h[r * n + c]));
      else
        EXPECT_TRUE(std::isnan(h[r * n + c]));
    }
  EXPECT_EQ(filled, static_cast<std::int64_t>(n) * 10);
}

TEST(VoidFill, RefusesParametersOutOfRangeNamingThem) {
  std::vector<float> h(16, 1.0f);
  for (const VoidFill& f : {VoidFill{0, 0}, VoidFill{-1, 0}, VoidFill{10001, 0},
                            VoidFill{std::numeric_limits<double>::quiet_NaN(), 0},
                            VoidFill{10, -1}, VoidFill{10, 101}}) {
    try {
      fillVoids(h, 4, 4, f);
      ADD_FAILURE() << f.max_distance << " " << f.smoothing_iterations << " was taken";
    } catch (const InvalidInput& e) {
      const bool distanceBad = !(f.max_distance > 0 && f.max_distance <= 10000);
      EXPECT_NE(std::string(e.what()).find(distanceBad ? "max_distance" : "smoothing_iterations"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_NO_THROW(fillVoids(h, 4, 4, {10000, 100}));
  EXPECT_THROW(fillVoids(h, 4, 5, {}), InvalidInput);
}

}  // namespace void_fill_test
}  // namespace terralux::geo
