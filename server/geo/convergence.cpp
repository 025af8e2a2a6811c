#include "geo/convergence.h"

#include <ogr_spatialref.h>

#include <cmath>
#include <memory>
#include <optional>

namespace terralux::geo {

namespace {

// Transforms between a projected CRS and WGS 84 (longitude first), or nothing.
struct GridTransforms {
  std::unique_ptr<OGRCoordinateTransformation> toGeo, toGrid;
  double upSign = 1;  // grid up is -row; with a geotransform's g[5] < 0 that is +y
  double bearingOfGridNorth(double x, double y) const;
};

std::optional<GridTransforms> gridTransforms(const Georeference& georef) {
  if (!georef.hasCrs() || georef.geographic) return std::nullopt;
  OGRSpatialReference src, wgs84;
  if (src.importFromWkt(georef.wkt.c_str()) != OGRERR_NONE) return std::nullopt;
  wgs84.importFromEPSG(4326);
  src.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  GridTransforms t;
  t.toGeo.reset(OGRCreateCoordinateTransformation(&src, &wgs84));
  t.toGrid.reset(OGRCreateCoordinateTransformation(&wgs84, &src));
  if (!t.toGeo || !t.toGrid) return std::nullopt;
  t.upSign = georef.geotransform[5] < 0 ? 1 : -1;
  return t;
}

// gamma (radians) at projected coordinates (x, y): step a short way due north and see where
// the step points on the grid. NaN where a transform fails.
double GridTransforms::bearingOfGridNorth(double x, double y) const {
  double lon = x, lat = y;
  if (!toGeo->Transform(1, &lon, &lat)) return NAN;
  constexpr double kStepDeg = 1e-4;  // about 11 m: far below any projection's curvature
  double nx[2] = {lon, lon}, ny[2] = {lat - kStepDeg, lat + kStepDeg};
  if (lat + kStepDeg > 90) ny[1] = 90, ny[0] = 90 - 2 * kStepDeg;
  if (!toGrid->Transform(2, nx, ny)) return NAN;
  const double east = nx[1] - nx[0], up = (ny[1] - ny[0]) * upSign;
  return -std::atan2(east, up);  // true north's grid bearing, negated
}

}  // namespace

double meridianConvergenceDeg(const Georeference& georef, int width, int height) {
  const auto t = gridTransforms(georef);
  if (!t) return 0;
  const auto& g = georef.geotransform;
  const double gamma = t->bearingOfGridNorth(g[0] + g[1] * width / 2.0, g[3] + g[5] * height / 2.0);
  return std::isfinite(gamma) ? gamma * 180.0 / M_PI : 0;
}

ConvergenceMap convergenceMap(const Georeference& georef, int width, int height, int step) {
  const auto t = gridTransforms(georef);
  if (!t) return ConvergenceMap::constant(width, height, 0);
  const auto& g = georef.geotransform;
  const int cols = ConvergenceMap::latticeSize(width, step);
  const int rows = ConvergenceMap::latticeSize(height, step);
  std::vector<double> samples;
  samples.reserve(static_cast<std::size_t>(cols) * rows);
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      const double col = ConvergenceMap::latticePosition(i, width, step) + 0.5;
      const double row = ConvergenceMap::latticePosition(j, height, step) + 0.5;
      const double gamma = t->bearingOfGridNorth(g[0] + g[1] * col, g[3] + g[5] * row);
      if (!std::isfinite(gamma)) return ConvergenceMap::constant(width, height, 0);
      samples.push_back(gamma);
    }
  return ConvergenceMap(width, height, step, std::move(samples));
}

}  // namespace terralux::geo
