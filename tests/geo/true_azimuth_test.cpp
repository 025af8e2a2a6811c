// Horizon bands of projected rasters are for the TRUE azimuths they are labelled with
// (engine/true_azimuth.h): scored against the exact reference (sub-cell ray march over bilinear
// heights) marched at each texel's own grid azimuth, true azimuth minus that texel's
// convergence, the convergence taken from GeographicLib or a closed form, not from the code
// under test. A real UTM DEM, a synthetic raster near a UTM zone edge (convergence near -2.8
// degrees, varying by 0.7 across it) and a polar stereographic one (varying by 2 degrees).
#include <GeographicLib/UTMUPS.hpp>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cpl_conv.h>
#include <functional>

#include "dem_path.h"
#include "engine/terrain_generator.h"
#include "engine/true_azimuth.h"
#include "geo/convergence.h"
#include "geo/raster_source.h"
#include "zone_edge_terrain.h"

namespace terralux::geo {
namespace {

using GammaFn = std::function<double(int col, int row)>;  // radians

struct Errors {
  double median, p95, p99;
};

// |band - reference| in degrees at every `stride`-th texel (each axis) and every direction,
// the reference marched at the band's labelled azimuth minus the texel's convergence.
Errors scoreAtLabels(const Heightfield& f, const HorizonField& bands, const GammaFn& gamma,
                     const HorizonOptions& o, int stride, Executor& ex) {
  HorizonOptions exact = o;
  // (The reference is exact between its samples: no finer steps needed.)
  const int cols = (f.width() + stride - 1) / stride, rows = (f.height() + stride - 1) / stride;
  std::vector<double> err(static_cast<std::size_t>(cols) * rows * bands.directions());
  ex.parallelFor(static_cast<std::size_t>(rows), [&](std::size_t j0, std::size_t j1) {
    for (std::size_t j = j0; j < j1; ++j)
      for (int i = 0; i < cols; ++i) {
        const int c = i * stride, r = static_cast<int>(j) * stride;
        const double g = gamma(c, r);
        for (int k = 0; k < bands.directions(); ++k) {
          const double ref = referenceHorizon(f, c, r, bands.azimuth(k) - g, exact);
          err[(j * cols + i) * bands.directions() + k] =
              std::fabs(degrees(bands.at(k, c, r) - ref));
        }
      }
  });
  auto q = [&](double p) {
    auto it = err.begin() + static_cast<std::ptrdiff_t>(p * (err.size() - 1));
    std::nth_element(err.begin(), it, err.end());
    return *it;
  };
  return {q(0.5), q(0.95), q(0.99)};
}

std::string wktOf(int epsg) {
  OGRSpatialReference s;
  s.importFromEPSG(epsg);
  char* wkt = nullptr;
  s.exportToWkt(&wkt);
  std::string out = wkt;
  CPLFree(wkt);
  return out;
}

// GeographicLib's convergence (its gamma: the same convention) at texel centres of a UTM 11N
// raster with geotransform gt.
GammaFn utm11Gamma(const std::array<double, 6>& gt) {
  return [gt](int col, int row) {
    double lat, lon, gamma, k;
    GeographicLib::UTMUPS::Reverse(11, true, gt[0] + gt[1] * (col + 0.5),
                                   gt[3] + gt[5] * (row + 0.5), lat, lon, gamma, k);
    return radians(gamma);
  };
}

struct Case {
  Heightfield field;
  Georeference georef;
  GammaFn gamma;
};

// Synthetic terrain centred on projected coordinates (x, y) of EPSG `epsg`, north up.
Case synthetic(const TerrainSpec& spec, double x, double y, int epsg) {
  const double half = spec.width * spec.cell_size / 2;
  Case c{generateTerrain(spec), {}, {}};
  c.georef.geotransform = {x - half, spec.cell_size, 0, y + half, 0, -spec.cell_size};
  c.georef.wkt = wktOf(epsg);
  return c;
}

// Scores the true-azimuth bands and, as a control inside the test, the same sweep labelled
// with grid azimuths (today's bands), which must miss where the convergence is not small.
void expectTrueAzimuths(const char* what, const Case& c, double tolerance, bool gridMustMiss) {
  ThreadPool pool;
  HorizonOptions o;
  o.curvature = true;
  const auto sweep = makeHorizonMethod("sweep");
  const ConvergenceMap map = convergenceMap(c.georef, c.field.width(), c.field.height());
  // The map against the independent convergence, at a few texels.
  for (int r : {0, c.field.height() / 2, c.field.height() - 1}) {
    for (int col : {0, c.field.width() / 3, c.field.width() - 1}) {
      ASSERT_NEAR(degrees(map.at(col, r)), degrees(c.gamma(col, r)), 1e-3) << col << "," << r;
    }
  }
  const HorizonField bands = trueAzimuthHorizons(*sweep, c.field, o, map, tolerance, pool);
  const Errors e = scoreAtLabels(c.field, bands, c.gamma, o, 2, pool);
  const HorizonField grid = sweep->compute(c.field, o, pool);
  const Errors g = scoreAtLabels(c.field, grid, c.gamma, o, 2, pool);
  std::printf("%s: convergence %.3f to %.3f deg, %d runs; at labelled true azimuths median "
              "%.4f p95 %.4f p99 %.4f deg; grid-labelled median %.4f p95 %.4f p99 %.4f\n",
              what, degrees(map.min()), degrees(map.max()), trueAzimuthRuns(map, tolerance),
              e.median, e.p95, e.p99, g.median, g.p95, g.p99);
  EXPECT_LE(e.median, 0.02) << what;
  if (gridMustMiss) {
    EXPECT_GT(g.median, 0.02) << what << ": the control does not discriminate";
  }
}

TEST(TrueAzimuth, RealUtmDemBandsMatchTheirLabels) {
  const auto path = terralux::test::requireDem("bigtujunga_utm11_30m.tif");
  if (path.empty()) return;
  const RasterSource src(path.string());
  constexpr int x0 = 500, y0 = 250, n = 160;
  Case c{src.read(x0, y0, n, n), src.georef(), {}};
  auto& g = c.georef.geotransform;
  g[0] += g[1] * x0;
  g[3] += g[5] * y0;
  c.gamma = utm11Gamma(g);
  expectTrueAzimuths("bigtujunga crop", c, radians(0.05), true);
}

// Synthetic terrain near a UTM zone edge (zone_edge_terrain.h): convergence -3.2 to -2.4.
TEST(TrueAzimuth, NearAUtmZoneEdge) {
  geo::Terrain t = test::zoneEdgeTerrain();
  Case c{std::move(t.field), t.georef, {}};
  c.gamma = utm11Gamma(c.georef.geotransform);
  expectTrueAzimuths("UTM 11N at 120.1 W, 64 N", c, radians(0.05), true);
}

// The same in the southern hemisphere, UTM 11S at 120.1 W, 64 S: the convergence changes sign
// there (+2.4 to +3.2 degrees), so a formula right only in the north fails here.
TEST(TrueAzimuth, NearAUtmZoneEdgeInTheSouth) {
  TerrainSpec spec;
  spec.width = spec.height = 200;
  spec.cell_size = 200;
  spec.feature_size = 12000;
  int zone;
  bool north;
  double x, y, gamma, k;
  GeographicLib::UTMUPS::Forward(-64.0, -120.1, zone, north, x, y, gamma, k, 11);
  ASSERT_FALSE(north);
  ASSERT_GT(gamma, 2.0);
  Case c = synthetic(spec, x, y, 32711);
  const auto gt = c.georef.geotransform;
  c.gamma = [gt](int col, int row) {
    double lat, lon, g, kk;
    GeographicLib::UTMUPS::Reverse(11, false, gt[0] + gt[1] * (col + 0.5),
                                   gt[3] + gt[5] * (row + 0.5), lat, lon, g, kk);
    return radians(g);
  };
  expectTrueAzimuths("UTM 11S at 120.1 W, 64 S", c, radians(0.05), true);
}

// The Antarctic polar stereographic (EPSG:3031, central meridian 0): the convergence is
// atan2(x, y) (grid north points away from the south pole), 2 degrees across 40 km at 80 S.
TEST(TrueAzimuth, SouthPolarStereographic) {
  TerrainSpec spec;
  spec.width = spec.height = 160;
  spec.cell_size = 250;
  spec.feature_size = 12000;
  spec.relief = 1500;
  constexpr double kCentreY = 1.1e6;  // metres from the pole along 0 E: about 80 S
  Case c = synthetic(spec, 0, kCentreY, 3031);
  const auto gt = c.georef.geotransform;
  c.gamma = [gt](int col, int row) {
    return -std::atan2(gt[0] + gt[1] * (col + 0.5), gt[3] + gt[5] * (row + 0.5));
  };
  expectTrueAzimuths("EPSG:3031 at 80 S", c, radians(0.05), true);
}

// NSIDC north polar stereographic (EPSG:3413, central meridian 45 W): there the convergence
// is the longitude east of the central meridian, atan2(x, -y), 2 degrees across 40 km at 80 N.
TEST(TrueAzimuth, PolarStereographic) {
  TerrainSpec spec;
  spec.width = spec.height = 160;
  spec.cell_size = 250;
  spec.feature_size = 12000;
  spec.relief = 1500;
  constexpr double kCentreY = -1.1e6;  // metres from the pole along 45 W: about 80 N
  Case c = synthetic(spec, 0, kCentreY, 3413);
  const auto gt = c.georef.geotransform;
  c.gamma = [gt](int col, int row) {
    return std::atan2(gt[0] + gt[1] * (col + 0.5), -(gt[3] + gt[5] * (row + 0.5)));
  };
  expectTrueAzimuths("EPSG:3413 at 80 N", c, radians(0.05), true);
}

}  // namespace
}  // namespace terralux::geo
