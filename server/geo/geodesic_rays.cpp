#include "geo/geodesic_rays.h"

#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/GeodesicLine.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/errors.h"

namespace terralux::geo {

GeodesicRays::GeodesicRays(const std::array<double, 6>& g, int rows)
    : lat0_(g[3] + g[5] / 2), dlat_(g[5]), dlon_(g[1]) {
  if (g[2] != 0 || g[4] != 0 || !(dlon_ != 0) || !(dlat_ != 0) || !std::isfinite(lat0_) ||
      rows < 1)
    throw InvalidInput("geodesic rays: a north-up geographic grid is needed");
  const double first = lat0_, last = lat0_ + dlat_ * (rows - 1);
  const double edge = std::fabs(dlat_) * 1e-6;  // a pole to rounding
  const double north = std::max(first, last) + std::fabs(dlat_) / 2;
  const double south = std::min(first, last) - std::fabs(dlat_) / 2;
  latMax_ = north >= 90 - edge ? std::max(first, last) : std::numeric_limits<double>::infinity();
  latMin_ = south <= -90 + edge ? std::min(first, last) : -std::numeric_limits<double>::infinity();
  double quarter = 0;
  GeographicLib::Geodesic::WGS84().Inverse(0, 0, 90, 0, quarter);
  turn_ = 4 * quarter;
}

void GeodesicRays::offsets(double row, double azimuth, std::span<const double> distances,
                           std::span<double> dcol, std::span<double> drow) const {
  using GeographicLib::Geodesic;
  const double lat = lat0_ + dlat_ * row;
  // A start past a pole (a row beyond the raster's edge) has no geodesic: no samples.
  if (!(std::fabs(lat) <= 90)) {
    std::fill(dcol.begin(), dcol.end(), std::numeric_limits<double>::quiet_NaN());
    std::fill(drow.begin(), drow.end(), std::numeric_limits<double>::quiet_NaN());
    return;
  }
  const unsigned caps =
      Geodesic::LATITUDE | Geodesic::LONGITUDE | Geodesic::LONG_UNROLL | Geodesic::DISTANCE_IN;
  const GeographicLib::GeodesicLine line(Geodesic::WGS84(), lat, 0,
                                         azimuth * 180 / 3.14159265358979323846, caps);
  for (std::size_t i = 0; i < distances.size(); ++i) {
    double lat2 = 0, lon2 = 0, unused = 0;
    // Unrolled: a ray that passes a pole goes on 180 degrees of longitude away, not back.
    line.GenPosition(false, distances[i], caps, lat2, lon2, unused, unused, unused, unused,
                     unused, unused);
    const bool polar = lat2 > latMax_ || lat2 < latMin_;
    dcol[i] = polar ? std::numeric_limits<double>::quiet_NaN() : lon2 / dlon_;
    drow[i] = (lat2 - lat) / dlat_;
  }
}

}  // namespace terralux::geo
