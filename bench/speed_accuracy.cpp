// speed_accuracy: every horizon configuration's time and error side by side, for the chart.
//   speed_accuracy OUT.csv OUT.md [DEM_DIR]
// Horizon error: at each of 128 azimuths, the configuration's horizon interpolated between its
// own directions against the truth there (what a sun at any azimuth sees).
// Terrains: a 256 x 256 fractal and a 256 x 256 crop of bigtujunga_utm11_30m.tif (when
// DEM_DIR is given; missing there, it is left out outside CI and fails in CI). Ground truth: `reference` at 128 directions and full distance for horizon
// angles, and an independent Monte Carlo ray tracer over the bilinear heightfield (1024
// stratified cosine-weighted rays per texel) for the sky view factor, the sun's visibility
// and a lightmap (sun + uniform sky, no interreflection, hard shadows: lightmap_rel_rms).
// The whole lightmap (lm_* columns: clear skies with three suns and the overcast sky, soft
// shadows, two bounces, each interreflection form) against the path tracer of
// tests/reference (lightmap_score.h). Times are medians of 3 runs in this process, 2 threads.
// Writes the CSV and a markdown table with the Pareto front.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "chart_truth.h"
#include "engine/far_field.h"
#include "engine/horizon.h"
#include "engine/horizon_methods.h"
#include "engine/lighting_geometry.h"
#include "engine/lightmap.h"
#include "engine/sun.h"
#include "lightmap_score.h"

namespace {

using namespace terralux;
using Clock = std::chrono::steady_clock;

using bench::kTruthDirections;
using bench::Truth;
const std::vector<bench::Sun>& kSuns = bench::chartSuns();
using bench::kSkyRadiance;
const InterreflectionMode kForms[3] = {InterreflectionMode::kNone,
                                       InterreflectionMode::kNeighbourhood,
                                       InterreflectionMode::kLocal};

struct Row {
  std::string terrain, family, config;
  int directions = 0;
  double seconds = 0, horizonMean = 0, horizonP99 = 0, svfMean = 0, svfP99 = 0,
         sunMismatch = 0, lightmapRms = 0;
  bench::LightmapError traced[3];  // against the path tracer, per form (kForms)
  bool pareto = false;
};

double median3(const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < 3; ++i) {
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[1];
}

// Errors of one configuration's horizons (and the lighting made from them) against the truth.
// ownSun: every sun's horizon swept at its own azimuth (LightingParams::sun_horizon, by the
// sweep with options `o`), its time added to each relight's.
void score(const Heightfield& f, const Truth& truth, const bench::LightmapTruth& traced,
           HorizonField horizons, bool normalTable, bool ownSun, const HorizonOptions& o,
           Row& row, ThreadPool& pool) {
  const auto sweep = makeHorizonMethod("sweep");
  const bench::ErrorStats he = bench::horizonError(f, truth, horizons);
  row.horizonMean = he.mean;
  row.horizonP99 = he.p99;
  const LightingGeometry g(f, std::move(horizons), pool);
  const bench::ErrorStats se = bench::svfError(f, truth, g.svf);
  row.svfMean = se.mean;
  row.svfP99 = se.p99;
  std::size_t mismatch = 0, count = 0;
  double sq = 0, ref = 0;
  for (std::size_t s = 0; s < kSuns.size(); ++s) {
    LightingParams lp;
    lp.sun_azimuth = kSuns[s].azimuth;
    lp.sun_elevation = kSuns[s].elevation;
    lp.sky_params.model = SkyModelKind::kUniform;
    lp.sky_params.uniform_radiance = {kSkyRadiance, kSkyRadiance, kSkyRadiance};
    lp.interreflection = InterreflectionMode::kNone;
    lp.normal_table = normalTable;
    std::vector<float> own;
    if (ownSun) own = sweep->computeAlong(f, o, lp.sun_azimuth, pool);
    lp.sun_horizon = own;
    const Lightmap lm = relight(g, lp, pool);
    const std::vector<float> vis =
        sunVisibility(g, lp.sun_azimuth, lp.sun_elevation, lp.sun_radius, pool, own);
    for (std::size_t i = 0; i < truth.points.size(); ++i) {
      const std::size_t idx = f.index(truth.points[i].col, truth.points[i].row);
      const Vec3 n = g.normals[idx];
      const double sx = std::sin(lp.sun_azimuth) * std::cos(lp.sun_elevation),
                   sy = std::cos(lp.sun_azimuth) * std::cos(lp.sun_elevation),
                   sz = std::sin(lp.sun_elevation);
      if (n.x * sx + n.y * sy + n.z * sz > 0) {
        mismatch += (vis[idx] > 0.5f) != (truth.sunVisible[s][i] != 0);
        ++count;
      }
      const double diff = lm.irradiance[idx].g - truth.irradiance[s][i];
      sq += diff * diff;
      ref += truth.irradiance[s][i] * truth.irradiance[s][i];
    }
  }
  row.sunMismatch = count ? static_cast<double>(mismatch) / count : 0;
  row.lightmapRms = std::sqrt(sq / ref);
  auto states = bench::scoredLightings();
  for (auto& s : states) s.params.normal_table = normalTable;
  double sunSeconds = 0;
  const auto own = ownSun ? bench::sunHorizons(*sweep, f, o, states, pool, &sunSeconds)
                          : std::vector<std::vector<float>>{};
  for (int m = 0; m < 3; ++m) {
    row.traced[m] = bench::scoreLightmap(g, traced, states, kForms[m], pool, own);
    row.traced[m].seconds += sunSeconds;
  }
}

// Tiles of 64 from a window with an apron, far field beyond (the windowed service's way).
HorizonField tiledWithFarField(const Heightfield& f, const HorizonOptions& o, int apron,
                               ThreadPool& pool) {
  const HeightPyramid pyramid(f);
  HorizonField out(o.directions, f.width(), f.height());
  const auto sweep = makeHorizonMethod("sweep");
  const int t = 64;
  for (int ty = 0; ty * t < f.height(); ++ty)
    for (int tx = 0; tx * t < f.width(); ++tx) {
      const int w = std::min(t, f.width() - tx * t), h = std::min(t, f.height() - ty * t);
      const int x0 = std::max(0, tx * t - apron), y0 = std::max(0, ty * t - apron);
      const int x1 = std::min(f.width(), tx * t + w + apron), y1 = std::min(f.height(), ty * t + h + apron);
      const Heightfield near = f.crop(x0, y0, x1 - x0, y1 - y0);
      FarFieldOptions far;
      far.near_distance = apron * f.dx();
      const HorizonField part = nearAndFarHorizons(*sweep, near, tx * t - x0, ty * t - y0, w, h,
                                                   x0, y0, 1, pyramid.levels, far, o, pool);
      for (int k = 0; k < o.directions; ++k) {
        out.setAzimuth(k, part.azimuth(k));
        for (int r = 0; r < h; ++r)
          for (int c = 0; c < w; ++c) out.plane(k)[f.index(tx * t + c, ty * t + r)] = part.at(k, c, r);
      }
    }
  return out;
}


}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: speed_accuracy OUT.csv OUT.md [DEM_DIR]\n");
    return 2;
  }
  ThreadPool pool(2);
  std::vector<std::pair<std::string, Heightfield>> terrains;
  if (!bench::chartTerrains(argc > 3 ? argv[3] : "", terrains)) return 1;
  std::vector<Row> rows;
  for (const auto& [name, f] : terrains) {
    std::fprintf(stderr, "speed_accuracy: %s: ground truth ...\n", name.c_str());
    const Truth truth = bench::groundTruth(f, pool);
    const bench::LightmapTruth traced =
        bench::traceTruth(f, truth.points, bench::scoredLightings(), {}, pool);
    std::fprintf(stderr, "speed_accuracy: %s: lightmap truth traced in %.1f s, noise %.4f\n",
                 name.c_str(), traced.seconds, traced.noise);
    auto run = [&](const std::string& family, const std::string& config, int d,
                   const std::function<HorizonField(const HorizonOptions&)>& compute,
                   bool normalTable = false, bool ownSun = false) {
      HorizonOptions o;
      o.directions = d;
      HorizonField h;
      Row row;
      row.terrain = name;
      row.family = family;
      row.config = config;
      row.directions = d;
      row.seconds = median3([&] { h = compute(o); });
      score(f, truth, traced, std::move(h), normalTable, ownSun, o, row, pool);
      std::fprintf(stderr, "  %-10s %-26s %8.4f s  horizon %.3f/%.2f deg  svf %.4f  sun %.4f  lm %.4f"
                   "  traced %.4f/%.4f/%.4f\n",
                   family.c_str(), config.c_str(), row.seconds, row.horizonMean, row.horizonP99,
                   row.svfMean, row.sunMismatch, row.lightmapRms, row.traced[0].rms,
                   row.traced[1].rms, row.traced[2].rms);
      rows.push_back(row);
    };
    auto method = [&](const char* m, double maxCells = 0) {
      return [&f, &pool, m, maxCells](HorizonOptions o) {
        if (maxCells > 0) o.max_distance = maxCells * f.dx();
        return makeHorizonMethod(m)->compute(f, o, pool);
      };
    };
    for (int d : {8, 16}) run("reference", "reference D=" + std::to_string(d), d, method("reference"));
    for (int d : {4, 8, 16, 32, 64, 128}) run("sweep", "sweep D=" + std::to_string(d), d, method("sweep"));
    run("sweep", "sweep D=16 normal table", 16, method("sweep"), true);
    for (int d : {4, 8, 16, 32, 64})
      run("sweep own sun", "sweep D=" + std::to_string(d) + " own sun", d, method("sweep"), false,
          true);
    for (int d : {8, 16, 32})
      for (int cells : {16, 64})
        run("scan", "scan D=" + std::to_string(d) + " " + std::to_string(cells) + " cells", d,
            method("scan", cells));
    run("seed", "seed D=8", 8, method("seed"));
    for (int apron : {16, 32})
      for (int d : {8, 16, 32, 64})
        run("far field", "tiles 64, apron " + std::to_string(apron) + ", D=" + std::to_string(d), d,
            [&, apron](const HorizonOptions& o) { return tiledWithFarField(f, o, apron, pool); });
  }
  // Pareto front per terrain, on (time, mean horizon error): nothing both faster and more
  // accurate. The own-sun rows are sweep's horizons again (they differ in the lightmap only).
  auto horizonsOnly = [](const Row& r) { return r.family != "sweep own sun"; };
  for (Row& r : rows) {
    r.pareto = horizonsOnly(r);
    for (const Row& q : rows)
      if (r.pareto && horizonsOnly(q) && &q != &r && q.terrain == r.terrain && q.seconds <= r.seconds &&
          q.horizonMean <= r.horizonMean &&
          (q.seconds < r.seconds || q.horizonMean < r.horizonMean))
        r.pareto = false;
  }
  std::ofstream csv(argv[1]);
  csv << "terrain,family,config,directions,seconds,horizon_mean_deg,horizon_p99_deg,svf_mean_abs,"
         "svf_p99,sun_mismatch,lightmap_rel_rms,pareto";
  for (InterreflectionMode m : kForms)
    for (const char* what : {"rel_rms", "p99", "relight_seconds"})
      csv << ",lm_" << interreflectionName(m) << '_' << what;
  csv << '\n';
  for (const Row& r : rows) {
    csv << '"' << r.terrain << "\"," << r.family << ",\"" << r.config << "\"," << r.directions << ','
        << r.seconds << ',' << r.horizonMean << ',' << r.horizonP99 << ',' << r.svfMean << ','
        << r.svfP99 << ',' << r.sunMismatch << ',' << r.lightmapRms << ',' << (r.pareto ? 1 : 0);
    for (const bench::LightmapError& e : r.traced) csv << ',' << e.rms << ',' << e.p99 << ',' << e.seconds;
    csv << '\n';
  }
  std::ofstream md(argv[2]);
  md << "| terrain | configuration | seconds | horizon mean / p99 (deg) | SVF mean / p99 | sun "
        "mismatch | lightmap rel. RMS | Pareto | traced lightmap rel. RMS / p99: none | "
        "neighbourhood | local |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const Row& r : rows) {
    std::snprintf(buf, sizeof buf,
                  "| %s | %s | %.4f | %.3f / %.2f | %.4f / %.3f | %.4f | %.4f | %s | %.4f / %.3f "
                  "| %.4f / %.3f | %.4f / %.3f |\n",
                  r.terrain.c_str(), r.config.c_str(), r.seconds, r.horizonMean, r.horizonP99,
                  r.svfMean, r.svfP99, r.sunMismatch, r.lightmapRms, r.pareto ? "yes" : "",
                  r.traced[0].rms, r.traced[0].p99, r.traced[1].rms, r.traced[1].p99,
                  r.traced[2].rms, r.traced[2].p99);
    md << buf;
  }
  std::fprintf(stderr, "speed_accuracy: wrote %s and %s\n", argv[1], argv[2]);
  return 0;
}
