#include "chart_truth.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "dem_path.h"
#include "engine/sun.h"
#include "engine/horizon_methods.h"
#include "engine/lighting_geometry.h"
#include "engine/math.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"

namespace terralux::bench {

bool chartTerrains(const std::string& dem_dir,
                   std::vector<std::pair<std::string, Heightfield>>& terrains) {
  TerrainSpec spec;
  spec.width = spec.height = 256;
  spec.seed = 21;
  terrains.emplace_back("fractal 256^2 (30 m)", generateTerrain(spec));
  if (dem_dir.empty()) return true;
  const auto path = std::filesystem::path(dem_dir) / "bigtujunga_utm11_30m.tif";
  if (std::filesystem::exists(path)) {
    const geo::Terrain t = geo::readTerrain(path.string());
    terrains.emplace_back("bigtujunga 256^2 crop (30 m)",
                          t.field.crop((t.field.width() - 256) / 2, (t.field.height() - 256) / 2, 256, 256));
    return true;
  }
  std::fprintf(stderr, "chart terrains: %s\n", test::demMissing(path).c_str());
  return !test::inCi();
}

const std::vector<Sun>& chartSuns() {
  static const std::vector<Sun> suns = {{radians(135), radians(12)}, {radians(250), radians(30)},
                                        {radians(80), radians(5)}};
  return suns;
}

bool occluded(const Heightfield& f, int col, int row, double dx, double dy, double dz) {
  const double z0 = f.at(col, row) + 0.01;
  const double step = 0.5 * std::min(f.dx(), f.dy());
  const double horizontal = std::hypot(dx, dy);
  if (horizontal < 1e-9) return false;
  for (double t = step;; t += step) {
    const double x = col + t * dx / f.dx(), y = row - t * dy / f.dy();
    if (x < 0 || y < 0 || x > f.width() - 1 || y > f.height() - 1) return false;
    if (z0 + t * dz < detail::bilinear(f, x, y)) return true;
  }
}

Truth groundTruth(const Heightfield& f, Executor& pool) {
  Truth t;
  t.points = evaluationTexels(f, kStride, kMargin);
  const std::size_t n = t.points.size();
  t.horizon.resize(n * kTruthDirections);
  t.svf.resize(n);
  HorizonOptions o;
  const auto normals = computeNormals(f);
  pool.parallelFor(n, [&](std::size_t b, std::size_t e) {
    std::uniform_real_distribution<double> u(0, 1);
    for (std::size_t i = b; i < e; ++i) {
      // Seeded per texel: the truth is then the same whatever the pool's chunks (seeded per
      // chunk, it moved with the thread count and the chunking: the chart's SVF errors
      // moved by about 4 % when ThreadPool's chunks became guided).
      std::mt19937 rng(static_cast<unsigned>(i));
      const Texel p = t.points[i];
      for (int k = 0; k < kTruthDirections; ++k)
        t.horizon[i * kTruthDirections + k] =
            referenceHorizon(f, p.col, p.row, 2 * kPi * k / kTruthDirections, o);
      // Cosine-weighted directions about the normal, 32 x 32 strata.
      const Vec3 nz = normals[f.index(p.col, p.row)];
      const Vec3 a = std::fabs(nz.x) < 0.9f ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
      auto cross = [](const Vec3& l, const Vec3& q) {
        return Vec3{l.y * q.z - l.z * q.y, l.z * q.x - l.x * q.z, l.x * q.y - l.y * q.x};
      };
      const Vec3 nx = normalize(cross(a, nz));
      const Vec3 ny = cross(nz, nx);
      int open = 0, total = 0;
      for (int si = 0; si < 32; ++si)
        for (int sj = 0; sj < 32; ++sj) {
          const double u1 = (si + u(rng)) / 32, u2 = (sj + u(rng)) / 32;
          const double rr = std::sqrt(u1), phi = 2 * kPi * u2;
          const double lx = rr * std::cos(phi), ly = rr * std::sin(phi), lz = std::sqrt(1 - u1);
          const double dx = lx * nx.x + ly * ny.x + lz * nz.x;
          const double dy = lx * nx.y + ly * ny.y + lz * nz.y;
          const double dz = lx * nx.z + ly * ny.z + lz * nz.z;
          ++total;
          // Below the horizontal it sees ground (the sky is the upper hemisphere).
          if (dz > 0 && !occluded(f, p.col, p.row, dx, dy, dz)) ++open;
        }
      t.svf[i] = static_cast<double>(open) / total;
    }
  });
  for (const Sun& s : chartSuns()) {
    std::vector<char> vis(n);
    std::vector<double> e(n);
    const double dni = directNormalIrradiance(s.elevation, 3).g;
    const double sx = std::sin(s.azimuth) * std::cos(s.elevation),
                 sy = std::cos(s.azimuth) * std::cos(s.elevation), sz = std::sin(s.elevation);
    pool.parallelFor(n, [&](std::size_t b, std::size_t en) {
      for (std::size_t i = b; i < en; ++i) {
        const Texel p = t.points[i];
        const Vec3 nn = normals[f.index(p.col, p.row)];
        const double cosine = std::max(0.0, nn.x * sx + nn.y * sy + nn.z * sz);
        vis[i] = cosine > 0 && !occluded(f, p.col, p.row, sx, sy, sz);
        e[i] = dni * cosine * vis[i] + kSkyRadiance * kPi * t.svf[i];
      }
    });
    t.sunVisible.push_back(std::move(vis));
    t.irradiance.push_back(std::move(e));
  }
  return t;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

namespace {
ErrorStats stats(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return {sum / static_cast<double>(v.size()), percentile(v, 0.99)};
}
}  // namespace

ErrorStats horizonError(const Heightfield& f, const Truth& truth, const HorizonField& horizons) {
  std::vector<double> e;
  e.reserve(truth.points.size() * kTruthDirections);
  for (std::size_t i = 0; i < truth.points.size(); ++i) {
    const Texel p = truth.points[i];
    for (int tk = 0; tk < kTruthDirections; ++tk)
      e.push_back(degrees(std::fabs(
          horizons.interpolated(2 * kPi * tk / kTruthDirections, f.index(p.col, p.row)) -
          truth.horizon[i * kTruthDirections + tk])));
  }
  return stats(e);
}

ErrorStats svfError(const Heightfield& f, const Truth& truth, std::span<const float> svf) {
  std::vector<double> e;
  e.reserve(truth.points.size());
  for (std::size_t i = 0; i < truth.points.size(); ++i)
    e.push_back(std::fabs(svf[f.index(truth.points[i].col, truth.points[i].row)] - truth.svf[i]));
  return stats(e);
}

}  // namespace terralux::bench
