// Far-field rays on a geographic raster that follow geodesics (WGS 84, GeographicLib): a ray
// of start azimuth a runs where the geodesic of that azimuth runs, and its distances are
// geodesic, instead of straight in (longitude, latitude) at its start row's metric. Where the
// raster reaches a pole, a ray that passes within half a row of it (nearer the pole than any
// sample) reads nothing there and goes on down the other side, 180 degrees of longitude on.
#pragma once

#include <array>

#include "engine/far_field.h"

namespace terralux::geo {

class GeodesicRays final : public FarRayPaths {
 public:
  // The base grid's GDAL geotransform, in degrees (north up: no rotation terms), and its rows.
  GeodesicRays(const std::array<double, 6>& geotransform, int rows);
  void offsets(double row, double azimuth, std::span<const double> distances,
               std::span<double> dcol, std::span<double> drow) const override;
  double turn() const override { return turn_; }

 private:
  double lat0_, dlat_, dlon_;  // latitude of row 0's centre; degrees per row and per column
  // Beyond these latitudes (the polar rows' centres where the raster reaches a pole, no bound
  // elsewhere) a ray has no samples, yet goes on.
  double latMin_, latMax_;
  double turn_;  // a meridian's length: a geodesic is back near its start after it
};

}  // namespace terralux::geo
