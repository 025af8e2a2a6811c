// Far-field rays on geographic rasters follow the geodesic of their start azimuth
// (geo::GeodesicRays): a peak whose flank the geodesic crosses is seen as a ray marched along
// that geodesic sees it, where a straight grid ray misses it by tenths of a degree; near the
// poles every far horizon is finite, and a ray goes on past the pole.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/executor.h"
#include "engine/far_field.h"
#include "geo/geodesic_rays.h"
#include "geodesic_scene.h"

namespace terralux {
namespace {

using namespace geodesic_scene;

// The far horizon (degrees) of the scene's observer along az, straight or along geodesics.
double sceneFarHorizon(const Scene& sc, const Heightfield& f, double az, bool geodesic,
                       const FarFieldOptions& far, const HorizonOptions& o) {
  const HeightPyramid pyramid(f);
  std::vector<HeightLevel> levels{{&f, 1}};
  levels.insert(levels.end(), pyramid.levels.begin(), pyramid.levels.end());
  const geo::GeodesicRays rays(
      {sc.lon0 - sc.dlon / 2, sc.dlon, 0, sc.latTop + sc.dlat / 2, 0, -sc.dlat}, sc.h);
  FarFieldOptions options = far;
  options.paths = geodesic ? &rays : nullptr;
  const int c = sc.observerCol(), r = sc.observerRow();
  return farHorizon(levels, c, r, f.at(c, r), az * kDeg, f.dx(), f.dy(), 1, options, o) / kDeg;
}

// bench/far_field_geodesy's table: at 60 N a straight ray is 1.4 km off the geodesic at
// 100 km (0.78 degrees of azimuth), at 89 N 44 km; and the same in the southern hemisphere,
// where the geodesics bend the other way.
TEST(GeodesicFarField, RaysFollowTheGeodesicOfTheirStartAzimuth) {
  HorizonOptions o;
  o.curvature = true;
  FarFieldOptions far;
  far.near_distance = 10e3;
  for (const double lat : {60.0, 89.0, -60.0, -89.0})
    for (const double az : {45.0, 90.0}) {
      const double s = 100e3;
      const Scene sc = sceneFor(lat, az, s);
      const Heightfield f = sceneHeights(sc, az, s, false, o.dropCoefficient());
      const double ref =
          geodesicReference(sc, f, az, far.near_distance, o.dropCoefficient()) / kDeg;
      const double geodesic = sceneFarHorizon(sc, f, az, true, far, o);
      const double straight = sceneFarHorizon(sc, f, az, false, far, o);
      std::printf("%.0f N, azimuth %.0f, peak's flank at 100 km: reference %.4f, geodesic rays "
                  "%+.4f, straight %+.4f degrees off\n",
                  lat, az, ref, geodesic - ref, straight - ref);
      EXPECT_NEAR(geodesic, ref, 0.05) << lat << " N, azimuth " << az;
      // The scene tells the two apart: the straight ray passes beside the flank.
      EXPECT_GT(std::fabs(straight - ref), 0.2) << lat << " N, azimuth " << az;
    }
}

// A band from 80 degrees to a pole (the north's, or the south's), 0.1 degree cells, all
// round: flat, with a broad 3000 m peak at 89.45 degrees on the far side of the pole from
// column 0. The polar row is row 0 in the north, the last row in the south.
struct PolarBand {
  static constexpr int kW = 3600, kH = 100;
  static constexpr double kCell = 0.1;
  bool south;
  double sign;  // +1 in the north, -1 in the south
  int polarRow;
  Heightfield field;
  std::vector<Heightfield> coarse;
  std::vector<HeightLevel> levels;
  geo::GeodesicRays rays;
  // Latitude of row r's centre.
  double latitude(double r) const { return south ? -80 - kCell * (r + 0.5) : 90 - kCell * (r + 0.5); }
  explicit PolarBand(bool inSouth)
      : south(inSouth), sign(inSouth ? -1 : 1), polarRow(inSouth ? kH - 1 : 0),
        rays({-180, kCell, 0, inSouth ? -80.0 : 90.0, 0, -kCell}, kH) {
    std::vector<float> z(static_cast<std::size_t>(kW) * kH);
    for (int r = 0; r < kH; ++r)
      for (int c = 0; c < kW; ++c) {
        const double d = haversine(latitude(r), -180 + kCell * (c + 0.5), sign * 89.45, 0.05);
        z[static_cast<std::size_t>(r) * kW + c] = static_cast<float>(3000 * std::exp(-d * d / (2 * 40e3 * 40e3)));
      }
    const auto [dx, dy] = cellAt(latitude(polarRow), kCell, kCell);
    field = Heightfield(kW, kH, dx, dy, std::move(z));
    // Levels of whole base cells wrap (3600 / 4 = 900 columns a turn).
    coarse.push_back(halveResolution(field));
    coarse.push_back(halveResolution(coarse.back()));
    levels = {{&field, 1, 0, 0, kW}, {&coarse[0], 2, 0, 0, kW / 2}, {&coarse[1], 4, 0, 0, kW / 4}};
  }
};

// The reference across the pole: the geodesic poleward from column 0's polar row in 100 m
// steps, columns wrapped; nearer the pole than the polar row there are no samples.
double acrossThePole(const PolarBand& b, double near, double drop) {
  const double lat0 = b.latitude(b.polarRow), lon0 = -180 + PolarBand::kCell / 2;
  const GeographicLib::GeodesicLine line(Geodesic::WGS84(), lat0, lon0, b.south ? 180 : 0);
  double best = -1e6;
  for (double t = near; t < 400e3; t += 100) {
    double la = 0, lo = 0;
    line.Position(t, la, lo);
    if (b.sign * la > b.sign * lat0) continue;
    const double y = std::clamp((b.latitude(0) - la) / PolarBand::kCell, 0.0, PolarBand::kH - 1.0);
    double x = (lo - lon0) / PolarBand::kCell;
    x -= PolarBand::kW * std::floor(x / PolarBand::kW);
    const int c = static_cast<int>(x) % PolarBand::kW, c1 = (c + 1) % PolarBand::kW;
    const int r = std::min(static_cast<int>(y), PolarBand::kH - 2);
    const double fx = x - std::floor(x), fy = y - r;
    const Heightfield& f = b.field;
    const double h = (1 - fy) * ((1 - fx) * f.at(c, r) + fx * f.at(c1, r)) +
                     fy * ((1 - fx) * f.at(c, r + 1) + fx * f.at(c1, r + 1));
    best = std::max(best, (h - drop * t * t - f.at(0, b.polarRow)) / t);
  }
  return std::atan(best);
}

// At both poles.
TEST(GeodesicFarField, GoesOnPastThePoleAndStaysFiniteThere) {
  for (const bool south : {false, true}) {
    SCOPED_TRACE(south ? "south pole" : "north pole");
    const PolarBand band(south);
    HorizonOptions o;
    o.curvature = true;
    FarFieldOptions far;
    far.near_distance = 2e3;  // within the polar rows' cap (5.6 km of the pole) at first
    far.paths = &band.rays;
    const double drop = o.dropCoefficient();
    // Poleward from 89.95 degrees, 179.95 W: over the pole to the peak 61 km beyond it. The
    // base level only: the coarse ones are chosen by the smaller cell side (9.7 m east-west
    // here, 11 km north-south), so they would smooth the peak away; the path is what is tested.
    const std::vector<HeightLevel> base{band.levels[0]};
    const double az = south ? 3.14159265358979323846 : 0.0;
    const int pr = band.polarRow;
    const double geodesic = farHorizon(base, 0, pr, band.field.at(0, pr), az, band.field.dx(),
                                       band.field.dy(), 1, far, o);
    FarFieldOptions straight = far;
    straight.paths = nullptr;
    const double grid = farHorizon(base, 0, pr, band.field.at(0, pr), az, band.field.dx(),
                                   band.field.dy(), 1, straight, o);
    const double ref = acrossThePole(band, far.near_distance, drop);
    std::printf("%s over the pole: reference %.4f, geodesic rays %.4f, straight %.4f degrees\n",
                south ? "south" : "north", ref / kDeg, geodesic / kDeg, grid / kDeg);
    EXPECT_NEAR(geodesic / kDeg, ref / kDeg, 0.02);
    EXPECT_LT(grid / kDeg, ref / kDeg - 1);  // a straight ray leaves the raster at the pole

    // Every far horizon of the two polar rows (89.95 and 89.85 degrees), 16 directions,
    // finite and within [-90, 90] degrees; a NaN one would leave the -2 below (max() passes
    // it by).
    const int y0 = south ? PolarBand::kH - 2 : 0;
    const Heightfield window = band.field.crop(0, y0, PolarBand::kW, 2);
    HorizonField h(16, window.width(), window.height());
    for (int k = 0; k < h.directions(); ++k) {
      h.setAzimuth(k, 2 * 3.14159265358979323846 * k / h.directions());
      std::fill(h.plane(k).begin(), h.plane(k).end(), -2.f);
    }
    far.spacing = 16;
    InlineExecutor one;
    addFarField(h, window, 0, y0, 1, band.levels, far, o, one);
    int bad = 0;
    for (int k = 0; k < h.directions(); ++k)
      for (const float v : h.plane(k))
        if (!(std::isfinite(v) && std::fabs(v) <= 1.5708f)) ++bad;
    EXPECT_EQ(bad, 0) << "of " << h.directions() * window.size();
  }
}

}  // namespace
}  // namespace terralux
