// A windowed geographic terrain's tiles see distant terrain along geodesics: at 60 N a peak
// 200 km east, whose flank the geodesic of azimuth 90 crosses, is in the served tile's
// horizon as a ray marched along that geodesic sees it (a straight grid ray runs 5.4 km north
// of it there and misses it: bench/far_field_geodesy).
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <cstdio>

#include "geodesic_scene.h"
#include "scratch_dir.h"
#include "service/geometry_cache.h"

namespace terralux::service {
namespace {

using namespace geodesic_scene;

TEST(GeodesicTile, FarFieldFollowsTheGeodesicOfTheTrueAzimuth) {
  const double lat = 60, az = 90, s = 200e3;
  const Scene sc = sceneFor(lat, az, s);
  HorizonOptions o;
  o.curvature = true;  // as the service has it for a raster with a CRS
  const Heightfield f = sceneHeights(sc, az, s, false, o.dropCoefficient());
  const std::string path = (test::scratchDir("terralux-geodesic-tile-") / "peak.tif").string();
  geo::Georeference g;
  g.geotransform = {sc.lon0 - sc.dlon / 2, sc.dlon, 0, sc.latTop + sc.dlat / 2, 0, -sc.dlat};
  OGRSpatialReference wgs84;
  wgs84.SetWellKnownGeogCS("WGS84");
  char* wkt = nullptr;
  wgs84.exportToWkt(&wkt);
  g.wkt = wkt;
  CPLFree(wkt);
  geo::writeGeoTiff(path, f.width(), f.height(), {f.heights()}, {"height"}, g);

  TerrainOptions options;
  options.tile_size = 64;
  options.directions = 8;  // direction 2: azimuth 90
  options.apron = 24;
  options.coarse_bytes = 64 << 10;  // levels 0 to 2 read a window at a time
  const ServedTerrain terrain("peak", std::make_shared<const geo::RasterSource>(path), options);
  ASSERT_TRUE(terrain.georef().geographic);
  ASSERT_NE(terrain.farRays(), nullptr);
  ThreadPool pool(2);
  GeometryCache cache(256u << 20, pool);
  const int col = sc.observerCol(), row = sc.observerRow();
  const int ts = terrain.tileSize();
  const auto tile = cache.get(terrain, 0, col / ts, row / ts);
  const double served =
      tile.geometry->horizons.at(2, col - tile.x0, row - tile.y0) / kDeg;
  const double ref = geodesicReference(sc, f, az, 1e3, o.dropCoefficient()) / kDeg;
  std::printf("60 N, the peak's flank 200 km east: served %.4f, geodesic reference %.4f "
              "degrees\n", served, ref);
  EXPECT_NEAR(served, ref, 0.05);
}

}  // namespace
}  // namespace terralux::service
