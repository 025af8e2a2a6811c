// Geographic rasters get each row's metric cell size (engine/latitude_strips.h): on a
// synthetic WGS 84 raster spanning 40 to 60 degrees north, the sweep's error against the exact
// reference (sub-cell ray march on a grid of the texel's own row's cell size, taken here from
// GeographicLib) is as small at the northern and southern edges as at the centre.
#include <GeographicLib/Geodesic.hpp>
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>

#include "engine/blended_runs.h"
#include "engine/latitude_strips.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "scratch_dir.h"

namespace terralux::geo {
namespace {

constexpr double kWest = -100, kStep = 0.1;  // degrees
constexpr int kSize = 200;                                   // 20 degrees a side

// A GeoTIFF in EPSG:4326 from latitude `north` 20 degrees south: terrain with ridges some
// 250 km long.
std::string writeGeographicRaster(double north) {
  TerrainSpec spec;
  spec.width = spec.height = kSize;
  spec.cell_size = 8000;  // nominal: the generator's metres only shape the noise
  spec.feature_size = 30000;
  spec.relief = 6000;
  spec.seed = 5;
  const Heightfield f = generateTerrain(spec);
  const std::string path = (test::scratchDir("terralux-latitude-test-") /
                            ("from" + std::to_string(static_cast<int>(north)) + ".tif")).string();
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  std::unique_ptr<GDALDataset, void (*)(GDALDataset*)> ds(
      drv->Create(path.c_str(), kSize, kSize, 1, GDT_Float32, nullptr),
      [](GDALDataset* d) { GDALClose(d); });
  double gt[6] = {kWest, kStep, 0, north, 0, -kStep};
  ds->SetGeoTransform(gt);
  OGRSpatialReference wgs84;
  wgs84.importFromEPSG(4326);
  ds->SetSpatialRef(&wgs84);
  std::vector<float> z(f.heights().begin(), f.heights().end());
  EXPECT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, kSize, kSize, z.data(), kSize, kSize,
                                           GDT_Float32, 0, 0),
            CE_None);
  return path;
}

// Median |error| (degrees) over rows [r0, r1), every second texel and row, all directions.
double medianError(const Heightfield& f, const HorizonField& h, double north, int r0, int r1,
                   Executor& ex) {
  HorizonOptions exact;
  exact.curvature = true;
  // (The reference is exact between its samples: no finer steps needed.)
  const auto& geod = GeographicLib::Geodesic::WGS84();
  std::vector<double> err;
  std::mutex m;
  ex.parallelFor(static_cast<std::size_t>((r1 - r0 + 1) / 2), [&](std::size_t j0, std::size_t j1) {
    std::vector<double> local;
    for (std::size_t j = j0; j < j1; ++j) {
      const int r = r0 + 2 * static_cast<int>(j);
      const double lat = north - kStep * (r + 0.5);
      double dx, dy;
      geod.Inverse(lat, 0, lat, kStep, dx);
      geod.Inverse(lat - kStep / 2, 0, lat + kStep / 2, 0, dy);
      const Heightfield own = f.withCellSize(dx, dy);
      for (int c = 0; c < f.width(); c += 2)
        for (int k = 0; k < h.directions(); ++k)
          local.push_back(std::fabs(
              degrees(h.at(k, c, r) - referenceHorizon(own, c, r, h.azimuth(k), exact))));
    }
    std::lock_guard lock(m);
    err.insert(err.end(), local.begin(), local.end());
  });
  auto mid = err.begin() + static_cast<std::ptrdiff_t>(err.size() / 2);
  std::nth_element(err.begin(), mid, err.end());
  return *mid;
}

struct Bands {
  double north, centre, south;
};

Bands bandErrors(const Heightfield& f, const HorizonField& h, double north, Executor& ex) {
  return {medianError(f, h, north, 10, 30, ex), medianError(f, h, north, 90, 110, ex),
          medianError(f, h, north, 170, 190, ex)};
}

// The raster whose top row is at `north`: each row's own cell size against the central one.
void expectEdgesAsGoodAsTheCentre(double north) {
  const Terrain t = readTerrain(writeGeographicRaster(north));
  ASSERT_EQ(t.row_dx.size(), static_cast<std::size_t>(kSize));
  // cos of the first row's latitude over the last's: 2/3 in the north (narrower cells nearer
  // the pole, at the top), 3/2 in the south (the pole at the bottom).
  EXPECT_NEAR(t.row_dx.front() / t.row_dx.back(),
              std::cos(radians(north - 0.05)) / std::cos(radians(north - 19.95)), 0.002);
  ThreadPool pool;
  HorizonOptions o;
  o.curvature = true;
  const auto sweep = makeHorizonMethod("sweep");
  constexpr double kTolerance = 0.01;
  const HorizonField h =
      latitudeTrueHorizons(*sweep, t.field, t.row_dx, t.row_dy, o, kTolerance, pool);
  const Bands e = bandErrors(t.field, h, north, pool);
  // The control: one cell size, the central latitude's.
  const Bands c = bandErrors(t.field, sweep->compute(t.field, o, pool), north, pool);
  std::printf("median error, rows 10-30 / 90-110 / 170-190: per-row cell size (%zu knots) "
              "%.5f / %.5f / %.5f deg; central cell size %.4f / %.4f / %.4f deg\n",
              latitudeKnots(t.row_dx, t.row_dy, kTolerance).size(), e.north, e.centre, e.south,
              c.north, c.centre, c.south);
  EXPECT_LT(e.centre, 0.005);  // the sweep's own error on this smooth terrain: 0.0006
  EXPECT_LE(e.north, 1.2 * e.centre);
  EXPECT_LE(e.south, 1.2 * e.centre);
  EXPECT_GT(std::max(c.north, c.south), 1.2 * c.centre) << "the control does not discriminate";
}

TEST(LatitudeTrue, EdgesOfA40To60NorthRasterAreAsGoodAsItsCentre) { expectEdgesAsGoodAsTheCentre(60); }

// Both hemispheres: 40 to 60 S, where the rows nearer the pole are the raster's last.
TEST(LatitudeTrue, EdgesOfA40To60SouthRasterAreAsGoodAsItsCentre) { expectEdgesAsGoodAsTheCentre(-40); }

// Knots run from the first row to the last, in order, with the cell sizes between two knots
// within the tolerance of each other.
TEST(LatitudeTrue, KnotsSpanTheRowsWithinTheTolerance) {
  std::vector<double> dx, dy;
  for (int r = 0; r < 500; ++r) {
    dx.push_back(100 * std::cos(radians(60 - 0.04 * r)));
    dy.push_back(111);
  }
  const auto knots = latitudeKnots(dx, dy, 0.001);
  ASSERT_GT(knots.size(), 10u);
  EXPECT_EQ(knots.front(), 0);
  EXPECT_EQ(knots.back(), 499);
  for (std::size_t j = 0; j + 1 < knots.size(); ++j) {
    ASSERT_LT(knots[j], knots[j + 1]);
    const auto [lo, hi] = std::minmax_element(dx.begin() + knots[j], dx.begin() + knots[j + 1] + 1);
    EXPECT_LE(*hi / *lo, 1.001 * 1.001 + 1e-12);
  }
}

// With a finite reach each knot runs on its own rows and those rays reach from them, not the
// whole raster (a global raster has hundreds of knots near its poles): the same horizons as
// every knot run on the whole raster, blended alike.
TEST(LatitudeTrue, KnotsRunOnTheirOwnRowsWhenRaysEndShort) {
  const Terrain t = readTerrain(writeGeographicRaster(60));
  ThreadPool pool;
  HorizonOptions o;
  o.curvature = true;
  o.max_distance = 40e3;  // 4 rows
  o.directions = 8;
  const auto sweep = makeHorizonMethod("sweep");
  const double tolerance = 0.01;
  const auto knots = latitudeKnots(t.row_dx, t.row_dy, tolerance);
  ASSERT_GT(knots.size(), 10u);
  const HorizonField banded =
      latitudeTrueHorizons(*sweep, t.field, t.row_dx, t.row_dy, o, tolerance, pool);
  std::vector<float> place(t.field.size());
  for (int r = 0, j = 0; r < t.field.height(); ++r) {
    while (j + 2 < static_cast<int>(knots.size()) && r > knots[j + 1]) ++j;
    for (int c = 0; c < t.field.width(); ++c)
      place[t.field.index(c, r)] =
          j + static_cast<float>(r - knots[j]) / static_cast<float>(knots[j + 1] - knots[j]);
  }
  const HorizonField whole = blendRuns(
      static_cast<int>(knots.size()), place,
      [&](int j) {
        return sweep->compute(t.field.withCellSize(t.row_dx[knots[j]], t.row_dy[knots[j]]), o,
                              pool);
      },
      pool);
  double worst = 0;
  for (int k = 0; k < o.directions; ++k)
    for (std::size_t i = 0; i < whole.texels(); ++i)
      worst = std::max(worst, std::fabs(double(banded.plane(k)[i]) - whole.plane(k)[i]));
  // Rounding only: the sweep's lines start from the band's first row, not the raster's.
  EXPECT_LT(worst, 1e-5) << "radians, over " << knots.size() << " knots";
}

}  // namespace
}  // namespace terralux::geo
