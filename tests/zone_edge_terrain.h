// A synthetic terrain near a UTM zone edge, shared by the tests of true azimuths: 200 x 200
// cells of 200 m in UTM zone 11 centred on 120.1 W, 64 N, 3.1 degrees west of the zone's
// central meridian, where the meridian convergence is near -2.8 degrees and varies by 0.7
// across the raster's 40 km.
#pragma once

#include <GeographicLib/UTMUPS.hpp>
#include <cpl_conv.h>
#include <ogr_spatialref.h>

#include "engine/terrain_generator.h"
#include "geo/raster_io.h"

namespace terralux::test {

inline geo::Terrain zoneEdgeTerrain() {
  TerrainSpec spec;
  spec.width = spec.height = 200;
  spec.cell_size = 200;
  spec.feature_size = 12000;
  int zone;
  bool north;
  double x, y, gamma, k;
  GeographicLib::UTMUPS::Forward(64.0, -120.1, zone, north, x, y, gamma, k, 11);
  geo::Terrain t;
  t.field = generateTerrain(spec);
  const double half = spec.width * spec.cell_size / 2;
  t.georef.geotransform = {x - half, spec.cell_size, 0, y + half, 0, -spec.cell_size};
  OGRSpatialReference srs;
  srs.importFromEPSG(32611);
  char* wkt = nullptr;
  srs.exportToWkt(&wkt);
  t.georef.wkt = wkt;
  CPLFree(wkt);
  t.description = "synthetic terrain at 120.1 W, 64 N in UTM 11N";
  return t;
}

}  // namespace terralux::test
