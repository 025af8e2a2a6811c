// A global raster served windowed (too large to hold: the globe at one arc-second is) closes
// east-west as the in-memory one does: a tile at the antimeridian sees the mountains on the
// other side through its near window, its clipmap windows and the held levels, so its
// horizons and lightmap are those of the same tile of the globe turned by 180 degrees.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <utility>

#include "engine/lightmap.h"
#include "globe_terrain.h"
#include "scratch_dir.h"
#include "service/geometry_cache.h"

namespace terralux::service {
namespace {

constexpr int kGlobeW = test::kGlobeWidth, kGlobeH = test::kGlobeHeight;  // 0.1 degree cells

// The globe as a GeoTIFF, and as a VRT of it turned 180 degrees (its columns 1800 on first).
struct GlobeFiles {
  std::string seam, turned;
};

const GlobeFiles& globeFiles() {
  static const GlobeFiles files = [] {
    GDALAllRegister();
    const auto dir = test::scratchDir("terralux-windowed-globe-");
    GlobeFiles f{(dir / "globe.tif").string(), (dir / "turned.vrt").string()};
    GDALDataset* ds = GetGDALDriverManager()->GetDriverByName("GTiff")->Create(
        f.seam.c_str(), kGlobeW, kGlobeH, 1, GDT_Float32, nullptr);
    double gt[6] = {-180, 0.1, 0, 90, 0, -0.1};
    ds->SetGeoTransform(gt);
    OGRSpatialReference wgs84;
    wgs84.SetWellKnownGeogCS("WGS84");
    ds->SetSpatialRef(&wgs84);
    // And one high peak at 177.5 E, 20 N: 25 cells west of the seam, past a tile's near
    // window (its apron and margin reach about 20), so tile (0, 9) east of the seam sees it
    // only through the far field, across the seam.
    std::vector<float> z = test::globeHeights();
    for (int r = 660; r < 740; ++r)
      for (int c = 3540; c < 3600; ++c) {
        const double dlon = -180 + 0.1 * (c + 0.5) - 177.5, dlat = 90 - 0.1 * (r + 0.5) - 20;
        z[static_cast<std::size_t>(r) * kGlobeW + c] +=
            static_cast<float>(8000 * std::exp(-(dlon * dlon + dlat * dlat) / (0.25 * 0.25)));
      }
    if (ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, kGlobeW, kGlobeH, z.data(), kGlobeW,
                                       kGlobeH, GDT_Float32, 0, 0, nullptr) != CE_None)
      throw std::runtime_error("cannot write the globe");
    GDALClose(ds);
    std::ofstream vrt(f.turned);
    vrt << "<VRTDataset rasterXSize=\"" << kGlobeW << "\" rasterYSize=\"" << kGlobeH << "\">\n"
        << "<SRS>EPSG:4326</SRS><GeoTransform>0, 0.1, 0, 90, 0, -0.1</GeoTransform>\n"
        << "<VRTRasterBand dataType=\"Float32\" band=\"1\">\n";
    for (const auto& [src, dst] : {std::pair{kGlobeW / 2, 0}, {0, kGlobeW / 2}})
      vrt << "<SimpleSource><SourceFilename>" << f.seam << "</SourceFilename><SourceBand>1"
          << "</SourceBand><SrcRect xOff=\"" << src << "\" yOff=\"0\" xSize=\"" << kGlobeW / 2
          << "\" ySize=\"" << kGlobeH << "\"/><DstRect xOff=\"" << dst << "\" yOff=\"0\" xSize=\""
          << kGlobeW / 2 << "\" ySize=\"" << kGlobeH << "\"/></SimpleSource>\n";
    vrt << "</VRTRasterBand></VRTDataset>\n";
    return f;
  }();
  return files;
}

// Windowed, held from `firstHeld`: the levels finer than it are read a window at a time
// (a tile's far field from clipmap windows of them that cross the seam), the held ones are
// whole (rays cross the seam in them). Tiles of 72 put the turned globe's tile 25 on the
// seam globe's tile 0; a short apron (12 cells, 130 km) leaves to the far field much of
// what a tile sees (a 4000 m peak is above the horizon out to about 230 km).
std::unique_ptr<ServedTerrain> windowedGlobe(const std::string& path, int firstHeld) {
  TerrainOptions o;
  o.tile_size = 72;
  o.directions = 8;
  o.apron = 12;
  o.coarse_bytes =
      static_cast<std::size_t>(kGlobeW >> firstHeld) * (kGlobeH >> firstHeld) * sizeof(float);
  return std::make_unique<ServedTerrain>("globe", std::make_shared<const geo::RasterSource>(path),
                                         o);
}

struct Difference {
  double horizonsRad = 0, lightmapRel = 0;
};

// Tile (x, y) of the seam globe against tile (x + 25) mod 50 of the turned one, over the
// tile's own texels (the last tile of a row is one column narrower than the others).
Difference compareTiles(GeometryCache& cache, const ServedTerrain& seam,
                        const ServedTerrain& turned, int level, int x, int y) {
  const int tilesX = seam.tilesX(level);
  const auto a = cache.get(seam, level, x, y), b = cache.get(turned, level, (x + tilesX / 2) % tilesX, y);
  const Window wa = seam.tileWindow(level, x, y);
  const Window wb = turned.tileWindow(level, (x + tilesX / 2) % tilesX, y);
  LightingParams p;
  p.sun_azimuth = radians(x == 0 ? 270 : 90);  // low, from across the seam
  p.sun_elevation = radians(8);
  InlineExecutor ex;
  const Lightmap la = relight(*a.geometry, p, ex), lb = relight(*b.geometry, p, ex);
  Difference d;
  double sq = 0, ref = 0;
  for (int r = 0; r < std::min(wa.h, wb.h); ++r)
    for (int c = 0; c < std::min(wa.w, wb.w); ++c) {
      const int ca = wa.x0 - a.x0 + c, ra = wa.y0 - a.y0 + r;
      const int cb = wb.x0 - b.x0 + c, rb = wb.y0 - b.y0 + r;
      for (int k = 0; k < a.geometry->directions; ++k)
        d.horizonsRad = std::max(d.horizonsRad, std::fabs(double(a.geometry->horizons.at(k, ca, ra)) -
                                                          b.geometry->horizons.at(k, cb, rb)));
      const double ia = la.irradiance[static_cast<std::size_t>(ra) * a.geometry->width + ca].r;
      const double ib = lb.irradiance[static_cast<std::size_t>(rb) * b.geometry->width + cb].r;
      EXPECT_TRUE(std::isfinite(ia)) << "texel " << c << "," << r;
      sq += (ia - ib) * (ia - ib);
      ref += ib * ib;
    }
  d.lightmapRel = std::sqrt(sq / std::max(ref, 1e-30));
  return d;
}

TEST(WindowedGlobe, TilesAtTheAntimeridianAreThoseOfTheTurnedGlobe) {
  for (const int firstHeld : {2, 1}) {
    const auto seam = windowedGlobe(globeFiles().seam, firstHeld);
    const auto turned = windowedGlobe(globeFiles().turned, firstHeld);
    ASSERT_TRUE(seam->windowed());
    ASSERT_EQ(seam->firstHeldLevel(), firstHeld);
    ASSERT_TRUE(seam->closesEastWest(0));
    ASSERT_TRUE(seam->closesEastWest(4));
    ASSERT_FALSE(seam->closesEastWest(5));  // 3600 / 32 is not whole
    ThreadPool pool(2);
    GeometryCache cache(512u << 20, pool);
    // Rows 11 (10 N: mountains either side of the seam), 9 (20 N: the far peak), 4 (60 N)
    // and 0 (the pole's row), the tiles east (0) and west (49) of the seam.
    double worstH = 0, worstL = 0;
    for (const auto& [x, y] : {std::pair{0, 11}, {49, 11}, {0, 9}, {0, 4}, {49, 4}, {0, 0}}) {
      const Difference d = compareTiles(cache, *seam, *turned, 0, x, y);
      std::printf("held from level %d, tile (%d, %d) against the turned globe's: horizons "
                  "within %.3g rad, lightmap relative RMS %.3g\n", firstHeld, x, y,
                  d.horizonsRad, d.lightmapRel);
      worstH = std::max(worstH, d.horizonsRad);
      worstL = std::max(worstL, d.lightmapRel);
    }
    EXPECT_LT(worstH, 1e-5) << "held from level " << firstHeld;
    EXPECT_LT(worstL, 1e-5) << "held from level " << firstHeld;
  }
}

}  // namespace
}  // namespace terralux::service
