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
#include "geodesic_scene.h"

namespace {

using namespace terralux;
using namespace terralux::geodesic_scene;
const double kLats[] = {0, 45, 60, 80, 89};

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
          const int c0 = sc.observerCol(), r0 = sc.observerRow();
          const double ref = geodesicReference(sc, f, az, far.near_distance, o.dropCoefficient());
          FarFieldOptions straight = far, geodesic = far;
          const geo::GeodesicRays rays({sc.lon0 - sc.dlon / 2, sc.dlon, 0,
                                        sc.latTop + sc.dlat / 2, 0, -sc.dlat}, sc.h);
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
  const geo::GeodesicRays rays({-d / 2, d, 0, latTop + d / 2, 0, -d}, base.height());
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
  for (int rep = 0; rep < 5; ++rep) {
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
  std::printf("far field per tile, median of 5: straight %.1f ms, geodesic %.1f ms\n",
              ts[2] * 1e3, tg[2] * 1e3);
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
