// Peers' rasters read back as terralux's horizon fields, for peer_score. The conversions:
//   GRASS r.horizon -d: one map per direction, named <base>_<angle> with the angle in degrees
//   COUNTER-CLOCKWISE FROM EAST and '_' for the decimal point (hor_011_25 is 11.25, hor_045
//   45 with a whole step; also with -c); values are elevation angles in degrees. Our azimuth
//   phi (clockwise from north) is its (90 - angle) mod 360, and values become radians. No
//   first-sample or border correction: r.horizon's own sampling is part of its error, and
//   the chart scores texels 16 cells from the border.
//   terralux-bake horizon: one band per direction, described "azimuth=<deg>" (clockwise from
//   north), values in degrees.
// Both must give equally spaced azimuths k * 360 / D from 0 (what HorizonField::interpolated
// needs); anything else is refused with the azimuths found.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "engine/horizon.h"

namespace terralux::bench {

struct Raster {
  int width = 0, height = 0;
  std::vector<std::vector<float>> bands;  // nodata -> NaN
  std::vector<std::string> descriptions;
};
Raster readRaster(const std::string& path);

// Our azimuth (degrees clockwise from north, in [0, 360)) of a GRASS r.horizon map name
// "<base>_<ddd>[_<decimals>]" (angle counter-clockwise from east); throws on another name.
double grassMapAzimuth(const std::string& map_name, const std::string& base);

// Every <base>_*.tif in `dir` (r.out.gdal exports named by their maps), as one field.
HorizonField importGrassHorizons(const std::string& dir, const std::string& base = "hor");
// A terralux-bake horizon GeoTIFF, as one field.
HorizonField importBakeHorizons(const std::string& path);

// (azimuth in degrees clockwise from north, plane in degrees) pairs -> a field in radians.
HorizonField horizonsFromDegrees(std::vector<std::pair<double, std::vector<float>>> planes,
                                 int width, int height, const std::string& what);

}  // namespace terralux::bench
