// Geographic test scenes for far-field rays (bench/far_field_geodesy, tests/geo): a raster
// around an observer, a feature placed on the geodesic of a given start azimuth, and the
// reference horizon marched along that geodesic (GeographicLib) over the same raster.
#pragma once

#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/GeodesicLine.hpp>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "engine/heightfield.h"

namespace terralux::geodesic_scene {

using GeographicLib::Geodesic;
inline constexpr double kDeg = 3.14159265358979323846 / 180;

// One cell's WGS 84 geodesic lengths east-west and north-south at a latitude, as
// geo::RasterSource::cellSizeAtRow takes them.
inline std::pair<double, double> cellAt(double lat, double dlon, double dlat) {
  double dx = 0, dy = 0;
  Geodesic::WGS84().Inverse(lat, 0, lat, dlon, dx);
  Geodesic::WGS84().Inverse(lat - dlat / 2, 0, std::min(90.0, lat + dlat / 2), 0, dy);
  return {dx, dy};
}

// Where a straight far-field ray (FarFieldOptions::paths null) is from (lat, 0) of azimuth az after s metres: straight in
// the grid at the start cell's metric size.
inline std::pair<double, double> straightAt(double lat, double az, double s) {
  const double d = 1.0 / 1200;
  const auto [dx, dy] = cellAt(lat, d, d);
  return {lat + s * std::cos(az * kDeg) / dy * d, s * std::sin(az * kDeg) / dx * d};
}

// A geographic raster around one observer at (lat, 0): dlat degrees a row, dlon a column.
struct Scene {
  double lat, dlat, dlon, lon0, latTop;  // lon0, latTop: row 0, column 0 centre
  int w, h;
  double col(double lon) const { return (lon - lon0) / dlon; }
  double row(double la) const { return (latTop - la) / dlat; }
  int observerCol() const { return static_cast<int>(std::lround(col(0))); }
  int observerRow() const { return static_cast<int>(std::lround(row(lat))); }
};

inline double haversine(double la1, double lo1, double la2, double lo2) {
  const double a = std::pow(std::sin((la2 - la1) * kDeg / 2), 2) +
                   std::cos(la1 * kDeg) * std::cos(la2 * kDeg) *
                       std::pow(std::sin((lo2 - lo1) * kDeg / 2), 2);
  return 2 * 6371008.8 * std::asin(std::min(1.0, std::sqrt(a)));
}

// The bounding box of both rays to s + pad, on whole rows and columns around the observer.
inline Scene sceneFor(double lat, double az, double s) {
  Scene sc{lat, 0.01, 0.01 / std::cos(lat * kDeg), 0, 0, 0, 0};
  double la0 = lat, la1 = lat, lo0 = 0, lo1 = 0;
  const GeographicLib::GeodesicLine line(Geodesic::WGS84(), lat, 0, az);
  for (double t = 0; t <= 1.3 * s + 40e3; t += 1e3) {
    double gla = 0, glo = 0;
    line.Position(t, gla, glo);
    const auto [sla, slo] = straightAt(lat, az, t);
    la0 = std::min({la0, gla, sla}), la1 = std::max({la1, gla, sla});
    lo0 = std::min({lo0, glo, slo}), lo1 = std::max({lo1, glo, slo});
  }
  const double padLat = 0.3, padLon = 0.3 / std::cos(lat * kDeg);
  const int north = static_cast<int>(std::min((la1 + padLat - lat) / sc.dlat,
                                              (90 - lat) / sc.dlat - 0.5));
  const int south = static_cast<int>((lat - la0 + padLat) / sc.dlat);
  const int west = static_cast<int>((padLon - lo0) / sc.dlon);
  const int east = static_cast<int>((lo1 + padLon) / sc.dlon);
  sc.latTop = lat + north * sc.dlat;
  sc.lon0 = -west * sc.dlon;
  sc.h = north + south + 1;
  sc.w = west + east + 1;
  return sc;
}

// A peak (Gaussian, sigma s / 16, at least 4 km) whose flank the geodesic crosses at s (its
// centre sigma to the right, where a sideways shift changes the height most), or a ridge (the
// same sigma across) all round the observer at distance s; 1500 m above the tangent plane
// where the geodesic meets it. Features much narrower than the far field's step (s / 32) are
// missed by both kinds of ray alike.
inline Heightfield sceneHeights(const Scene& sc, double az, double s, bool ridge, double drop) {
  const auto& g = Geodesic::WGS84();
  const double sigma = std::max(4e3, s / 16);
  double plat = 0, plon = 0, azi = 0;
  g.Direct(sc.lat, 0, az, s, plat, plon, azi);
  g.Direct(plat, plon, azi + 90, sigma, plat, plon);
  const double H = (1500 + drop * s * s) * (ridge ? 1 : std::exp(0.5));
  std::vector<float> z(static_cast<std::size_t>(sc.w) * sc.h);
  for (int r = 0; r < sc.h; ++r)
    for (int c = 0; c < sc.w; ++c) {
      const double la = sc.latTop - r * sc.dlat, lo = sc.lon0 + c * sc.dlon;
      const double d = ridge ? haversine(sc.lat, 0, la, lo) - s : haversine(plat, plon, la, lo);
      z[static_cast<std::size_t>(r) * sc.w + c] =
          static_cast<float>(H * std::exp(-d * d / (2 * sigma * sigma)));
    }
  const auto [dx, dy] = cellAt(sc.lat, sc.dlon, sc.dlat);
  return Heightfield(sc.w, sc.h, dx, dy, std::move(z));
}

inline double bilinearAt(const Heightfield& f, double x, double y) {
  const int c = std::clamp(static_cast<int>(std::floor(x)), 0, f.width() - 2);
  const int r = std::clamp(static_cast<int>(std::floor(y)), 0, f.height() - 2);
  const double fx = x - c, fy = y - r;
  return (1 - fy) * ((1 - fx) * f.at(c, r) + fx * f.at(c + 1, r)) +
         fy * ((1 - fx) * f.at(c, r + 1) + fx * f.at(c + 1, r + 1));
}

// The reference: the geodesic marched in 50 m steps from near to the raster's edge.
inline double geodesicReference(const Scene& sc, const Heightfield& f, double az,
                                double near, double drop) {
  const GeographicLib::GeodesicLine line(Geodesic::WGS84(), sc.lat, 0, az);
  const double h0 = f.at(sc.observerCol(), sc.observerRow());
  double best = -1e6;
  for (double t = near;; t += 50) {
    double la = 0, lo = 0;
    line.Position(t, la, lo);
    const double x = sc.col(lo), y = sc.row(la);
    if (x < 0 || y < 0 || x > f.width() - 1 || y > f.height() - 1) break;
    best = std::max(best, (bilinearAt(f, x, y) - drop * t * t - h0) / t);
  }
  return std::atan(best);
}

}  // namespace terralux::geodesic_scene
