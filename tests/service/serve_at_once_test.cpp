// Serving at once: a windowed raster too large to read before serving takes its
// coarse levels from one base sample in 2^L (it has no overviews), within seconds, and its
// tiles stay within the windowed tolerance of those whose coarse levels halve every sample.
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <vector>

#include "dem_path.h"
#include "engine/lightmap.h"
#include "scratch_dir.h"
#include "service/geometry_cache.h"

namespace terralux::service {
namespace {

// A side x side VRT of copies of the first 1200 x 1200 samples of `dem` (no overviews).
std::string repeatedVrt(const std::filesystem::path& dem, int side) {
  const auto path = test::scratchDir("terralux-serve-at-once-") / (std::to_string(side) + ".vrt");
  std::ofstream out(path);
  out << "<VRTDataset rasterXSize=\"" << side << "\" rasterYSize=\"" << side << "\">\n"
      << "<GeoTransform>0, 30, 0, 0, 0, -30</GeoTransform>\n"
      << "<VRTRasterBand dataType=\"Float32\" band=\"1\">\n";
  constexpr int t = 1200;
  for (int y = 0; y < side; y += t)
    for (int x = 0; x < side; x += t)
      out << "<SimpleSource><SourceFilename>" << dem.string() << "</SourceFilename>"
          << "<SourceBand>1</SourceBand><SrcRect xOff=\"0\" yOff=\"0\" xSize=\"" << t
          << "\" ySize=\"" << t << "\"/><DstRect xOff=\"" << x << "\" yOff=\"" << y
          << "\" xSize=\"" << t << "\" ySize=\"" << t << "\"/></SimpleSource>\n";
  out << "</VRTRasterBand></VRTDataset>\n";
  return path.string();
}

// 20000 x 20000 (1.6 GB as heights): the coarse levels start at level 2 (5000 x 5000, under
// the default 128 MiB), sampled from one row and column in 4, within 10 s of CPU time (wall
// time is the shared machine's load as much; serve_at_once_test.sh checks the server's);
// each held sample is the base sample under it.
TEST(ServeAtOnce, ALargeRasterWithoutOverviewsServesWithinSeconds) {
  const auto dem = test::requireDem("N44W072.hgt");
  if (dem.empty()) return;
  const auto raster = std::make_shared<const geo::RasterSource>(repeatedVrt(dem, 20000));
  TerrainOptions o;
  o.whole_read_cells = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const ServedTerrain terrain("big", raster, o);
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("20000 x 20000: coarse levels in %.2f s of CPU, %.2f s wall\n", cpu, wall);
  EXPECT_LT(cpu, 10);
  ASSERT_EQ(terrain.coarseSource(), CoarseSource::kSampled);
  ASSERT_EQ(terrain.firstHeldLevel(), 2);
  const Heightfield& held = terrain.heldLevel(2);
  for (const auto& [c, r] : {std::pair{0, 0}, {1, 1}, {777, 1234}, {4999, 4999}, {2500, 3}}) {
    const Heightfield base = raster->read(4 * c, 4 * r, 1, 1);
    EXPECT_EQ(held.at(c, r), base.at(0, 0)) << c << "," << r;
  }
  // A level-0 tile is served from it (near window read, far field from the sampled levels).
  ThreadPool pool(2);
  GeometryCache cache(1u << 30, pool);
  const auto tile = cache.get(terrain, 0, 40, 40);
  ASSERT_TRUE(tile.geometry);
  EXPECT_TRUE(std::isfinite(tile.geometry->horizons.at(0, 10, 10)));
}

// The same first level-0 tile from sampled coarse levels and from ones halving every base
// sample (what the server did before), on a 4800 x 4800 VRT of the same tiles held from
// level 2 as the 20000 x 20000 one is (the halved read of 20000 x 20000 alone takes half a
// minute): horizons within a mean of 0.1 and a p99 of 1 degree, lightmaps within 2 % RMS,
// the windowed tolerance (windowed_terrain_test.cpp).
TEST(ServeAtOnce, SampledCoarseLevelsGiveTheTileOfHalvedOnes) {
  const auto dem = test::requireDem("N44W072.hgt");
  if (dem.empty()) return;
  const auto raster = std::make_shared<const geo::RasterSource>(repeatedVrt(dem, 4800));
  TerrainOptions o;
  o.coarse_bytes = std::size_t{1200} * 1200 * sizeof(float);
  const ServedTerrain halved("halved", raster, o);
  o.whole_read_cells = 0;
  const ServedTerrain sampled("sampled", raster, o);
  ASSERT_EQ(halved.coarseSource(), CoarseSource::kHalved);
  ASSERT_EQ(sampled.coarseSource(), CoarseSource::kSampled);
  ASSERT_EQ(sampled.firstHeldLevel(), 2);
  EXPECT_NE(sampled.heldLevelsDigest(), halved.heldLevelsDigest());  // keys tell them apart
  ThreadPool pool(2);
  GeometryCache cache(1u << 30, pool);
  LightingParams p;
  p.sun_azimuth = radians(135);
  p.sun_elevation = radians(10);  // low: the far field decides much of the shadow
  InlineExecutor ex;
  const int tx = 9, ty = 9;  // the middle of the terrain
  const auto a = cache.get(halved, 0, tx, ty), b = cache.get(sampled, 0, tx, ty);
  ASSERT_EQ(a.x0, b.x0);
  ASSERT_EQ(a.geometry->width, b.geometry->width);
  std::vector<double> err;
  const HorizonField &ha = a.geometry->horizons, &hb = b.geometry->horizons;
  for (int k = 0; k < ha.directions(); ++k)
    for (int r = 0; r < ha.height(); ++r)
      for (int c = 0; c < ha.width(); ++c)
        err.push_back(degrees(std::fabs(ha.at(k, c, r) - hb.at(k, c, r))));
  std::sort(err.begin(), err.end());
  double mean = 0;
  for (double e : err) mean += e;
  mean /= static_cast<double>(err.size());
  const double p99 = err[static_cast<std::size_t>(0.99 * static_cast<double>(err.size() - 1))];
  const Lightmap la = relight(*a.geometry, p, ex), lb = relight(*b.geometry, p, ex);
  double sq = 0, ref = 0;
  for (std::size_t i = 0; i < la.irradiance.size(); ++i) {
    sq += std::pow(la.irradiance[i].r - lb.irradiance[i].r, 2);
    ref += std::pow(la.irradiance[i].r, 2);
  }
  const double rms = std::sqrt(sq / ref);
  std::printf("sampled against halved: horizons mean %.4f p99 %.4f max %.3f degrees; lightmap "
              "relative RMS %.5f\n", mean, p99, err.back(), rms);
  EXPECT_LT(mean, 0.1);
  EXPECT_LT(p99, 1.0);
  EXPECT_LT(rms, 0.02);
}

// A tile's clipmap windows below the held levels: under the read budget they halve every
// base sample (readLevelWindow); over it they take the held levels' samples, one base
// sample in 2^L, so that a tile of a raster of any size reads a bounded number of cells.
TEST(ServeAtOnce, ClipmapWindowsOverTheBudgetAreSampledLikeTheHeldLevels) {
  const auto dem = test::requireDem("N44W072.hgt");
  if (dem.empty()) return;
  const auto raster = std::make_shared<const geo::RasterSource>(repeatedVrt(dem, 4800));
  TerrainOptions o;
  o.coarse_bytes = std::size_t{1200} * 1200 * sizeof(float);
  o.whole_read_cells = std::int64_t{200} * 200;
  const ServedTerrain terrain("big", raster, o);
  ASSERT_EQ(terrain.firstHeldLevel(), 2);
  // Level 1, 30 x 30 (62 x 62 base cells with its margin): under the budget, halved.
  const Window small{100, 200, 30, 30};
  const Heightfield halved = terrain.heights(1, small);
  const Heightfield exact = readLevelWindow(*raster, 1, small);
  ASSERT_EQ(halved.width(), 30);
  int differ = 0;
  for (int r = 0; r < 30; ++r)
    for (int c = 0; c < 30; ++c) differ += halved.at(c, r) != exact.at(c, r);
  EXPECT_EQ(differ, 0);
  // Level 1, 160 x 120 (322 x 242 base cells): over it, base sample (2 c, 2 r) each.
  const Window large{1000, 700, 160, 120};
  const Heightfield sampled = terrain.heights(1, large);
  ASSERT_EQ(sampled.width(), 160);
  ASSERT_EQ(sampled.height(), 120);
  EXPECT_DOUBLE_EQ(sampled.dx(), 2 * raster->dx());
  differ = 0;
  for (int r = 0; r < 120; r += 7)
    for (int c = 0; c < 160; c += 5)
      differ += sampled.at(c, r) != raster->read(2 * (1000 + c), 2 * (700 + r), 1, 1).at(0, 0);
  EXPECT_EQ(differ, 0);
  // The last column and row of the level, where a window meets the raster's edge.
  const Window edge{2400 - 150, 2400 - 150, 150, 150};
  const Heightfield corner = terrain.heights(1, edge);
  EXPECT_EQ(corner.at(149, 149), raster->read(4798, 4798, 1, 1).at(0, 0));
}

// A raster with overviews (a GeoTIFF copy of the DEM, AVERAGE overviews at 2 and 4): the
// first held level (2) is its 1/4 overview, sample for sample.
TEST(ServeAtOnce, CoarseLevelsComeFromTheRastersOverviews) {
  const auto dem = test::requireDem("N44W072.hgt");
  if (dem.empty()) return;
  GDALAllRegister();
  const auto path = (test::scratchDir("terralux-serve-at-once-") / "ovr.tif").string();
  {
    GDALDataset* src = static_cast<GDALDataset*>(GDALOpen(dem.string().c_str(), GA_ReadOnly));
    ASSERT_TRUE(src);
    GDALDataset* copy = GetGDALDriverManager()->GetDriverByName("GTiff")->CreateCopy(
        path.c_str(), src, FALSE, nullptr, nullptr, nullptr);
    GDALClose(src);
    ASSERT_TRUE(copy);
    const int factors[2] = {2, 4};
    ASSERT_EQ(copy->BuildOverviews("AVERAGE", 2, factors, 0, nullptr, nullptr, nullptr), CE_None);
    GDALClose(copy);
  }
  const auto raster = std::make_shared<const geo::RasterSource>(path);
  TerrainOptions o;
  o.coarse_bytes = std::size_t{301} * 301 * sizeof(float);
  o.whole_read_cells = 0;
  const ServedTerrain terrain("ovr", raster, o);
  ASSERT_EQ(terrain.firstHeldLevel(), 2);
  ASSERT_EQ(terrain.coarseSource(), CoarseSource::kOverview);
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
  GDALRasterBand* quarter = ds->GetRasterBand(1)->GetOverview(1);
  ASSERT_EQ(quarter->GetXSize(), terrain.shape(2).width);
  std::vector<float> expected(static_cast<std::size_t>(quarter->GetXSize()) * quarter->GetYSize());
  ASSERT_EQ(quarter->RasterIO(GF_Read, 0, 0, quarter->GetXSize(), quarter->GetYSize(),
                              expected.data(), quarter->GetXSize(), quarter->GetYSize(),
                              GDT_Float32, 0, 0, nullptr), CE_None);
  GDALClose(ds);
  const Heightfield& held = terrain.heldLevel(2);
  int differ = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) differ += held.heights()[i] != expected[i];
  EXPECT_EQ(differ, 0);
}

}  // namespace
}  // namespace terralux::service
