// Far-field rays on a geographic raster that follow geodesics (WGS 84, GeographicLib): a ray
// of start azimuth a runs where the geodesic of that azimuth runs, and its distances are
// geodesic, instead of straight in (longitude, latitude) at its start row's metric.
#pragma once

#include <array>

#include "engine/far_field.h"

namespace terralux::geo {

class GeodesicRays final : public FarRayPaths {
 public:
  // The base grid's GDAL geotransform, in degrees (north up: no rotation terms).
  explicit GeodesicRays(const std::array<double, 6>& geotransform);
  void offsets(double row, double azimuth, std::span<const double> distances,
               std::span<double> dcol, std::span<double> drow) const override;

 private:
  double lat0_, dlat_, dlon_;  // latitude of row 0's centre; degrees per row and per column
};

}  // namespace terralux::geo
