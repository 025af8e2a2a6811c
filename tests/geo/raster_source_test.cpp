// RasterSource at open: a header's claimed size is checked before anything is sized from it.
#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/terrain_generator.h"
#include "geo/convergence.h"
#include "geo/raster_io.h"
#include "geo/raster_source.h"
#include "scratch_dir.h"
#include "test_rasters.h"

namespace terralux::geo {
namespace {

namespace fs = std::filesystem;

// A VRT of width x height Float32 cells with no sources (zeros): opening it reads nothing.
std::string emptyVrt(long long width, long long height) {
  std::ostringstream name;
  name << width << "x" << height << ".vrt";
  const fs::path p = terralux::test::scratchDir("terralux-geo-test-") / name.str();
  std::ofstream(p) << "<VRTDataset rasterXSize=\"" << width << "\" rasterYSize=\"" << height
                   << "\">\n  <GeoTransform>0, 30, 0, 0, 0, -30</GeoTransform>\n"
                   << "  <VRTRasterBand dataType=\"Float32\" band=\"1\"/>\n</VRTDataset>\n";
  return p.string();
}

// The message RasterSource's constructor throws for `path`, or "" when it opens.
std::string openError(const std::string& path) {
  try {
    const RasterSource source(path);
    return "";
  } catch (const RasterError& e) {
    return e.what();
  }
}

// The largest header GDAL takes, 2^31 - 1 a side: the server used to die of std::bad_alloc
// building its coarse levels, a whole read of std::length_error. Refused at open, naming the
// file and the size.
TEST(RasterSource, RefusesAnAbsurdSizeAtOpen) {
  const std::string path = emptyVrt(2147483647, 2147483647);
  const std::string why = openError(path);
  EXPECT_NE(why.find(path), std::string::npos) << why;
  EXPECT_NE(why.find("2147483647 x 2147483647 cells"), std::string::npos) << why;
  EXPECT_THROW(readTerrain(path), RasterError);
}

// The limits as documented: 2^40 cells (a 2^20 square opens, one row more does not) and 2^30
// a side (however few the cells).
TEST(RasterSource, SizeLimitsAreTheDocumentedOnes) {
  EXPECT_EQ(openError(emptyVrt(1 << 20, 1 << 20)), "");
  EXPECT_NE(openError(emptyVrt(1 << 20, (1 << 20) + 1)).find("1048576 x 1048577 cells"),
            std::string::npos);
  EXPECT_EQ(openError(emptyVrt(1 << 30, 16)), "");
  EXPECT_NE(openError(emptyVrt((1 << 30) + 1, 16)).find("1073741825 x 16 cells"),
            std::string::npos);
}

using test::RasterOrder;

// A fractal of the engine's generator with voids, 150 x 110 cells of 30 m in UTM zone 11 near
// its edge (so that grid north is off true north), written north up and in `order`.
struct Pair {
  fs::path north, other;
};
Pair writePair(RasterOrder order, const std::string& name) {
  TerrainSpec spec;
  spec.width = 150;
  spec.height = 110;
  spec.seed = 5;
  const Heightfield f = generateTerrain(spec);
  std::vector<float> h(f.heights().begin(), f.heights().end());
  for (int i = 0; i < 40; ++i) h[static_cast<std::size_t>(i * 37 % 110) * 150 + i * 11 % 150] = NAN;
  const std::array<double, 6> gt = {250000, 30, 0, 3800000, 0, -30};
  const fs::path dir = terralux::test::scratchDir("terralux-geo-test-");
  Pair p{dir / (name + "-north.tif"), dir / (name + ".tif")};
  test::writeRaster(p.north, 150, 110, h, gt, 32611);
  test::writeRaster(p.other, 150, 110, h, gt, 32611, order);
  return p;
}

void expectSameHeights(const Heightfield& a, const Heightfield& b, const std::string& what) {
  ASSERT_EQ(a.width(), b.width()) << what;
  ASSERT_EQ(a.height(), b.height()) << what;
  EXPECT_EQ(a.dx(), b.dx()) << what;
  EXPECT_EQ(a.dy(), b.dy()) << what;
  int differ = 0;
  for (int r = 0; r < a.height(); ++r)
    for (int c = 0; c < a.width(); ++c)
      differ += a.isVoid(c, r) != b.isVoid(c, r) || (!a.isVoid(c, r) && a.at(c, r) != b.at(c, r));
  EXPECT_EQ(differ, 0) << what << ": samples that differ";
}

// A file south up (positive y pixel size) or east to west is held north up: the same
// geotransform, windows, samples, cell sizes and convergence as the north-up file of the
// same ground. Read as it lay, the south-up file was mirrored (convergence -179.4 degrees on
// bigtujunga, its eastern horizons labelled west).
TEST(RasterSource, SouthUpAndEastToWestFilesReadAsTheirNorthUpGround) {
  for (const auto& [order, name] : {std::pair{RasterOrder::kSouthUp, std::string("south-up")},
                                    std::pair{RasterOrder::kEastToWest, std::string("east-to-west")}}) {
    const Pair files = writePair(order, name);
    const RasterSource north(files.north.string()), other(files.other.string());
    EXPECT_EQ(other.georef().rows_flipped, order == RasterOrder::kSouthUp) << name;
    EXPECT_EQ(other.georef().columns_flipped, order == RasterOrder::kEastToWest) << name;
    EXPECT_EQ(other.georef().geotransform, north.georef().geotransform) << name;
    EXPECT_EQ(other.width(), north.width());
    EXPECT_DOUBLE_EQ(meridianConvergenceDeg(other.georef(), other.width(), other.height()),
                     meridianConvergenceDeg(north.georef(), north.width(), north.height()))
        << name;
    expectSameHeights(other.read(0, 0, 150, 110), north.read(0, 0, 150, 110), name + " whole");
    expectSameHeights(other.read(13, 7, 50, 41), north.read(13, 7, 50, 41), name + " window");
    expectSameHeights(other.readSampled(4), north.readSampled(4), name + " one in 4");
    expectSameHeights(other.readSampled(4, 3, 2, 10, 9), north.readSampled(4, 3, 2, 10, 9),
                      name + " a window of one in 4");
    // What a GeoTIFF write gives back is laid out as the file was.
    EXPECT_EQ(other.georef().fileGeotransform(150, 110)[5] > 0, order == RasterOrder::kSouthUp);
    EXPECT_EQ(other.georef().fileGeotransform(150, 110)[1] < 0, order == RasterOrder::kEastToWest);
  }
}

// A VRT of 10 rows of `width` Float32 zeros in WGS 84 with the geotransform `gt`.
std::string geographicVrt(const std::string& name, int width, const std::string& gt) {
  const fs::path p = terralux::test::scratchDir("terralux-geo-test-") / (name + ".vrt");
  std::ofstream(p) << "<VRTDataset rasterXSize=\"" << width << "\" rasterYSize=\"10\">\n"
                   << "  <SRS>EPSG:4326</SRS>\n  <GeoTransform>" << gt << "</GeoTransform>\n"
                   << "  <VRTRasterBand dataType=\"Float32\" band=\"1\"/>\n</VRTDataset>\n";
  return p.string();
}

// Georeferencing off the globe is refused, naming what is wrong (it used to be read: cells
// of 0.019 x 670 m past the pole, a NaN origin served); half a cell past a pole, where a grid
// of cell-centred samples ends, is not.
TEST(RasterSource, GeoreferencingOffTheGlobeIsRefusedNamingIt) {
  EXPECT_NE(openError(geographicVrt("past-pole", 20, "0, 0.1, 0, 95, 0, -0.1")).find("past the poles"),
            std::string::npos);
  EXPECT_NE(openError(geographicVrt("past-south-pole", 20, "0, 0.1, 0, -89.5, 0, -0.1"))
                .find("past the poles"),
            std::string::npos);
  EXPECT_NE(openError(geographicVrt("nan-origin", 20, "nan, 0.1, 0, 45, 0, -0.1")).find("not finite"),
            std::string::npos);
  EXPECT_NE(openError(geographicVrt("wide", 4000, "-180, 0.1, 0, 45, 0, -0.1"))
                .find("more than the globe"),
            std::string::npos);
  EXPECT_EQ(openError(geographicVrt("centred", 3600, "-180, 0.1, 0, 90.05, 0, -0.1")), "");
}

// A global grid of 3601 columns whose last repeats the first (-180 and +180) is held as 3600
// that close east-west, as the same grid without the repeat is; writes put it back.
TEST(RasterSource, AGlobalGridRepeatingItsEdgeColumnClosesEastWest) {
  const RasterSource repeated(geographicVrt("repeat", 3601, "-180.05, 0.1, 0, 45, 0, -0.1"));
  EXPECT_EQ(repeated.width(), 3600);
  EXPECT_TRUE(repeated.georef().repeated_column);
  EXPECT_TRUE(wrapsEastWest(repeated.georef(), repeated.width()));
  const RasterSource plain(geographicVrt("plain", 3600, "-180.05, 0.1, 0, 45, 0, -0.1"));
  EXPECT_FALSE(plain.georef().repeated_column);
  EXPECT_TRUE(wrapsEastWest(plain.georef(), plain.width()));
}

// A geographic cell's sides are the WGS 84 ellipsoid's at its row: the parallel's arc of its
// longitudes, a/sqrt(1 - e^2 sin^2 phi) cos phi dlon, and the meridian's of its latitudes,
// a (1 - e^2)/(1 - e^2 sin^2 phi)^1.5 dlat (closed forms, not GeographicLib; the geodesic
// between two points of a parallel is shorter than its arc by 1e-6 here). The same in both
// hemispheres; at the rows against either pole, finite and positive.
TEST(RasterSource, GeographicCellsAreTheEllipsoidsLengthsAtTheirRowInBothHemispheres) {
  constexpr double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  constexpr double rad = 3.14159265358979323846 / 180;
  const double phi = 60 * rad, w = 1 - e2 * std::sin(phi) * std::sin(phi);
  const double dx = a / std::sqrt(w) * std::cos(phi) * 0.1 * rad;
  const double dy = a * (1 - e2) / (w * std::sqrt(w)) * 0.1 * rad;
  for (const char* gt : {"0, 0.1, 0, 60.5, 0, -0.1", "0, 0.1, 0, -59.5, 0, -0.1"}) {
    const RasterSource source(geographicVrt("cells", 20, gt));
    const auto [x, y] = source.cellSizeAtRow(5.0);  // the row edge at 60 N or 60 S
    EXPECT_NEAR(x / dx, 1, 1e-5) << gt << ": " << x << " m, expected " << dx;
    EXPECT_NEAR(y / dy, 1, 1e-5) << gt << ": " << y << " m, expected " << dy;
  }
  // 10 rows from 90 N to 89 N, and from 89 S to 90 S: the polar rows' centres and edges.
  const RasterSource north(geographicVrt("north-pole", 20, "0, 0.1, 0, 90, 0, -0.1"));
  const RasterSource south(geographicVrt("south-pole", 20, "0, 0.1, 0, -89, 0, -0.1"));
  for (const auto& [source, row] : {std::pair{&north, 0.0}, {&north, 0.5}, {&south, 9.5}, {&south, 10.0}}) {
    const auto [x, y] = source->cellSizeAtRow(row);
    EXPECT_TRUE(std::isfinite(x) && x > 0 && std::isfinite(y) && y > 0)
        << source->path() << " row " << row << ": " << x << " x " << y << " m";
  }
  // At the polar rows' centres (89.95 degrees) the parallel's arc: 9.75 m in both.
  const double polar = 89.95 * rad, wp = 1 - e2 * std::sin(polar) * std::sin(polar);
  const double dxPolar = a / std::sqrt(wp) * std::cos(polar) * 0.1 * rad;
  EXPECT_NEAR(north.cellSizeAtRow(0.5).first / dxPolar, 1, 1e-4);
  EXPECT_NEAR(south.cellSizeAtRow(9.5).first / dxPolar, 1, 1e-4);
}

// A band's scale and offset (raster_source.h: "a band scale and offset are applied"): an
// Int16 GeoTIFF of raw values v with scale 0.1 and offset 100 reads as v / 10 + 100 metres,
// windowed and sampled alike; its nodata stays a void, unscaled.
TEST(RasterSource, ABandsScaleAndOffsetAreApplied) {
  GDALAllRegister();
  const fs::path p = terralux::test::scratchDir("terralux-geo-test-") / "scaled.tif";
  constexpr int kW = 8, kH = 6;
  std::vector<std::int16_t> raw(kW * kH);
  for (int i = 0; i < kW * kH; ++i) raw[i] = static_cast<std::int16_t>(37 * i - 500);
  raw[kW + 2] = -32768;  // nodata at column 2, row 1
  {
    GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
        p.c_str(), kW, kH, 1, GDT_Int16, nullptr);
    ASSERT_NE(ds, nullptr);
    double gt[6] = {500000, 30, 0, 4000000, 0, -30};
    ds->SetGeoTransform(gt);
    GDALRasterBand* b = ds->GetRasterBand(1);
    b->SetScale(0.1);
    b->SetOffset(100);
    b->SetNoDataValue(-32768);
    ASSERT_EQ(b->RasterIO(GF_Write, 0, 0, kW, kH, raw.data(), kW, kH, GDT_Int16, 0, 0), CE_None);
    GDALClose(ds);
  }
  const RasterSource source(p.string());
  const Heightfield whole = source.read(0, 0, kW, kH);
  for (int r = 0; r < kH; ++r)
    for (int c = 0; c < kW; ++c) {
      if (c == 2 && r == 1) {
        EXPECT_TRUE(whole.isVoid(c, r));
        continue;
      }
      EXPECT_FALSE(whole.isVoid(c, r)) << c << ", " << r;
      EXPECT_NEAR(whole.at(c, r), raw[r * kW + c] * 0.1 + 100, 1e-4) << c << ", " << r;
    }
  const Heightfield window = source.read(3, 2, 4, 3);
  EXPECT_NEAR(window.at(0, 0), raw[2 * kW + 3] * 0.1 + 100, 1e-4);
  const Heightfield sampled = source.readSampled(2);  // the base sample (2i, 2j)
  EXPECT_NEAR(sampled.at(1, 2), raw[4 * kW + 2] * 0.1 + 100, 1e-4);
}

// A rotated or sheared geotransform, or one of zero cell size (raster_io.h), is refused at
// open, naming it, rather than read as a north-up grid of the wrong ground.
TEST(RasterSource, ARotatedOrShearedGeotransformIsRefused) {
  for (const char* gt : {"0, 0.1, 0.01, 45, 0, -0.1", "0, 0.1, 0, 45, 0.02, -0.1"})
    EXPECT_NE(openError(geographicVrt("rotated", 20, gt)).find("rotated or sheared"),
              std::string::npos)
        << gt;
  EXPECT_NE(openError(geographicVrt("flat-cells", 20, "0, 0.1, 0, 45, 0, 0")).find("zero cell size"),
            std::string::npos);
}

}  // namespace
}  // namespace terralux::geo
