// What far-field rays on a geographic raster miss by running straight in (longitude,
// latitude) instead of along geodesics (docs/accuracy-and-speed.md, "Geodesic far field"):
//   1. where the straight ray is against the geodesic of its start azimuth (GeographicLib);
//   2. the far horizon of a peak and of a ridge placed on that geodesic, from the far field
//      with straight rays and with geo::GeodesicRays, against a reference that marches the
//      geodesic in 50 m steps over the same raster (bilinear, the same curvature);
//   3. the far field of one 256 x 256 tile of a fractal terrain at 60 N, straight against
//      geodesic: the horizons' difference and the time of each (one thread).
// Usage: far_field_geodesy [positions|scenes|tile]... (all three without arguments)
#include <GeographicLib/Geodesic.hpp>
#include <GeographicLib/GeodesicLine.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "engine/executor.h"
#include "engine/far_field.h"
#include "engine/terrain_generator.h"
#include "geo/geodesic_rays.h"

namespace {

using namespace terralux;
using GeographicLib::Geodesic;
constexpr double kDeg = 3.14159265358979323846 / 180;
const double kLats[] = {0, 45, 60, 80, 89};

// One cell's WGS 84 geodesic lengths east-west and north-south at a latitude, as
// geo::RasterSource::cellSizeAtRow takes them.
std::pair<double, double> cellAt(double lat, double dlon, double dlat) {
  double dx = 0, dy = 0;
  Geodesic::WGS84().Inverse(lat, 0, lat, dlon, dx);
  Geodesic::WGS84().Inverse(lat - dlat / 2, 0, std::min(90.0, lat + dlat / 2), 0, dy);
  return {dx, dy};
}

// Where today's far field puts a ray from (lat, 0) of azimuth az after s metres: straight in
// the grid at the start cell's metric size.
std::pair<double, double> straightAt(double lat, double az, double s) {
  const double d = 1.0 / 1200;
  const auto [dx, dy] = cellAt(lat, d, d);
  return {lat + s * std::cos(az * kDeg) / dy * d, s * std::sin(az * kDeg) / dx * d};
}

void positions() {
  std::printf("## straight ray against the geodesic of the same start azimuth\n");
  std::printf("lat az  s_km  offset_m  azimuth_err_deg  distance_err_m  d2sin(az)tan(lat)/2R_m\n");
  const auto& g = Geodesic::WGS84();
  for (const double lat : kLats)
    for (const double az : {45.0, 90.0})
      for (const double s : {10e3, 50e3, 100e3, 200e3, 300e3}) {
        double glat = 0, glon = 0;
        g.Direct(lat, 0, az, s, glat, glon);
        const auto [slat, slon] = straightAt(lat, az, s);
        double offset = 0, dist = 0, azi1 = 0, azi2 = 0;
        g.Inverse(glat, glon, slat, slon, offset);
        g.Inverse(lat, 0, slat, slon, dist, azi1, azi2);
        double err = azi1 - az;
        err -= 360 * std::round(err / 360);
        const double bound = s * s * std::sin(az * kDeg) * std::tan(lat * kDeg) / (2 * 6371008.8);
        std::printf("%4.0f %3.0f %5.0f %9.1f %10.4f %12.1f %12.1f\n", lat, az, s / 1e3, offset,
                    err, dist - s, bound);
      }
}

// A geographic raster around one observer at (lat, 0): dlat degrees a row, dlon a column.
struct Scene {
  double lat, dlat, dlon, lon0, latTop;  // lon0, latTop: row 0, column 0 centre
  int w, h;
  double col(double lon) const { return (lon - lon0) / dlon; }
  double row(double la) const { return (latTop - la) / dlat; }
};

double haversine(double la1, double lo1, double la2, double lo2) {
  const double a = std::pow(std::sin((la2 - la1) * kDeg / 2), 2) +
                   std::cos(la1 * kDeg) * std::cos(la2 * kDeg) *
                       std::pow(std::sin((lo2 - lo1) * kDeg / 2), 2);
  return 2 * 6371008.8 * std::asin(std::min(1.0, std::sqrt(a)));
}

// The bounding box of both rays to s + pad, on whole rows and columns around the observer.
Scene sceneFor(double lat, double az, double s) {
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
Heightfield sceneHeights(const Scene& sc, double az, double s, bool ridge, double drop) {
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

double bilinearAt(const Heightfield& f, double x, double y) {
  const int c = std::clamp(static_cast<int>(std::floor(x)), 0, f.width() - 2);
  const int r = std::clamp(static_cast<int>(std::floor(y)), 0, f.height() - 2);
  const double fx = x - c, fy = y - r;
  return (1 - fy) * ((1 - fx) * f.at(c, r) + fx * f.at(c + 1, r)) +
         fy * ((1 - fx) * f.at(c, r + 1) + fx * f.at(c + 1, r + 1));
}

// The reference: the geodesic marched in 50 m steps from near to the raster's edge.
double geodesicReference(const Scene& sc, const Heightfield& f, double az, double near,
                         double drop) {
  const GeographicLib::GeodesicLine line(Geodesic::WGS84(), sc.lat, 0, az);
  const double r0 = sc.row(sc.lat);
  double best = -1e6;
  for (double t = near;; t += 50) {
    double la = 0, lo = 0;
    line.Position(t, la, lo);
    const double x = sc.col(lo), y = sc.row(la);
    if (x < 0 || y < 0 || x > f.width() - 1 || y > f.height() - 1) break;
    best = std::max(best, (bilinearAt(f, x, y) - drop * t * t - f.at(sc.col(0), r0)) / t);
  }
  return std::atan(best);
}

void scenes() {
  std::printf("\n## far horizon of a feature on the geodesic: error (deg) against the geodesic "
              "reference\n");
  std::printf("lat az  s_km  feature  reference_deg  straight_err  geodesic_err\n");
  HorizonOptions o;
  o.curvature = true;
  FarFieldOptions far;
  far.near_distance = 10e3;
  for (const double lat : kLats)
    for (const double az : {45.0, 90.0})
      for (const double s : {25e3, 50e3, 100e3, 200e3, 300e3})
        for (const bool ridge : {false, true}) {
          const Scene sc = sceneFor(lat, az, s);
          const Heightfield f = sceneHeights(sc, az, s, ridge, o.dropCoefficient());
          const HeightPyramid pyramid(f);
          std::vector<HeightLevel> levels{{&f, 1}};
          levels.insert(levels.end(), pyramid.levels.begin(), pyramid.levels.end());
          const double c0 = sc.col(0), r0 = sc.row(lat);
          const double ref = geodesicReference(sc, f, az, far.near_distance, o.dropCoefficient());
          FarFieldOptions straight = far, geodesic = far;
          const geo::GeodesicRays rays({sc.lon0 - sc.dlon / 2, sc.dlon, 0,
                                        sc.latTop + sc.dlat / 2, 0, -sc.dlat});
          geodesic.paths = &rays;
          const double hs = farHorizon(levels, c0, r0, f.at(c0, r0), az * kDeg, f.dx(), f.dy(),
                                       1, straight, o);
          const double hg = farHorizon(levels, c0, r0, f.at(c0, r0), az * kDeg, f.dx(), f.dy(),
                                       1, geodesic, o);
          std::printf("%4.0f %3.0f %5.0f  %-6s %10.4f %12.4f %12.4f\n", lat, az, s / 1e3,
                      ridge ? "ridge" : "peak", ref / kDeg, (hs - ref) / kDeg, (hg - ref) / kDeg);
        }
}

double seconds(auto&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void tile() {
  // 2048 x 2048 at 3 arc-seconds (about 93 x 46 m at 60 N) of the demo terrain's generator;
  // the middle 256 x 256 tile, its far field beyond 64 samples, 16 directions, curvature.
  const double d = 1.0 / 1200, lat = 60;
  TerrainSpec spec;
  spec.width = spec.height = 2048;
  spec.cell_size = 60;
  spec.relief = 3000;
  const Heightfield terrain = generateTerrain(spec);
  const auto [dx, dy] = cellAt(lat, d, d);
  const Heightfield base(terrain.width(), terrain.height(), dx, dy,
                         std::vector<float>(terrain.heights().begin(), terrain.heights().end()));
  const HeightPyramid pyramid(base);
  std::vector<HeightLevel> levels{{&base, 1}};
  levels.insert(levels.end(), pyramid.levels.begin(), pyramid.levels.end());
  const int x0 = 896, y0 = 896, n = 256;
  const Heightfield window = base.crop(x0, y0, n, n);
  HorizonOptions o;
  o.curvature = true;
  o.directions = 16;
  FarFieldOptions straight;
  straight.near_distance = 64 * std::min(dx, dy);
  FarFieldOptions geodesic = straight;
  const double latTop = lat + 1024 * d;
  const geo::GeodesicRays rays({-d / 2, d, 0, latTop + d / 2, 0, -d});
  geodesic.paths = &rays;
  InlineExecutor one;
  HorizonField hs(o.directions, n, n), hg(o.directions, n, n);
  for (int k = 0; k < o.directions; ++k) {
    hs.setAzimuth(k, 2 * 3.14159265358979323846 * k / o.directions);
    hg.setAzimuth(k, hs.azimuth(k));
    std::fill(hs.plane(k).begin(), hs.plane(k).end(), -2.f);
    std::fill(hg.plane(k).begin(), hg.plane(k).end(), -2.f);
  }
  std::vector<double> ts, tg;
  for (int rep = 0; rep < 3; ++rep) {
    ts.push_back(seconds([&] { addFarField(hs, window, x0, y0, 1, levels, straight, o, one); }));
    tg.push_back(seconds([&] { addFarField(hg, window, x0, y0, 1, levels, geodesic, o, one); }));
  }
  std::sort(ts.begin(), ts.end());
  std::sort(tg.begin(), tg.end());
  std::vector<double> diff;
  for (int k = 0; k < o.directions; ++k)
    for (std::size_t i = 0; i < hs.plane(k).size(); ++i)
      diff.push_back(std::fabs(hs.plane(k)[i] - hg.plane(k)[i]) / kDeg);
  std::sort(diff.begin(), diff.end());
  double mean = 0;
  for (const double v : diff) mean += v / diff.size();
  std::printf("\n## one 256 x 256 tile at 60 N (2048^2 at 3 arc-seconds), far field beyond 64 "
              "samples, 16 directions, one thread\n");
  std::printf("far field per tile, median of 3: straight %.1f ms, geodesic %.1f ms\n",
              ts[1] * 1e3, tg[1] * 1e3);
  std::printf("far horizon, geodesic against straight: mean %.4f, p99 %.4f, max %.4f deg\n",
              mean, diff[diff.size() * 99 / 100], diff.back());
}

}  // namespace

int main(int argc, char** argv) {
  const auto wanted = [&](const char* name) {
    if (argc < 2) return true;
    for (int i = 1; i < argc; ++i)
      if (std::strcmp(argv[i], name) == 0) return true;
    return false;
  };
  if (wanted("positions")) positions();
  if (wanted("scenes")) scenes();
  if (wanted("tile")) tile();
}
