// lightmap_accuracy: the engine's lightmap against the path tracer on every real DEM, per
// interreflection form and direction count (the default configuration's target is
// relative RMS <= 2 %).
//   lightmap_accuracy DEM_DIR [--dem FILE]... [--size N] [--stride S] [--samples K]
//                     [--directions D]... [--bounces B] [--per-state] [--check RMS]
// Each DEM: its central N x N samples (default 256), horizons by `sweep` (no curvature, as the
// tracer), lightmaps under lightmap_score.h's four lighting states, scored at every S-th texel
// (default 8) away from a 16-texel border. The truth: the mean of two traced runs of K
// cosine-weighted rays (default 1024), 64 sun points, B bounces (default 2); its noise is
// printed, and so is the spread of the relative RMS over the four interleaved sub-grids of
// spacing 2 S (how much the choice of texels moves it: the error has a heavy tail).
// --per-state: a row per lighting state as well.
// Each configuration is scored twice: with the sun's horizon interpolated between the
// directions ("interpolated"), and with the horizon at the sun's own azimuth ("own",
// LightingParams::sun_horizon, one more direction swept per sun position).
// --check RMS: only the default configuration (16 directions, neighbourhood form, the sun's
// own horizon), exits 1 if any DEM's relative RMS exceeds RMS (a missing DEM: skipped outside
// CI, failed in CI).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "dem_path.h"
#include "engine/horizon.h"
#include "geo/raster_io.h"
#include "lightmap_score.h"

using namespace terralux;

namespace {
// The texels of `truth` (and their traced values) for which keep(col, row) holds.
template <class Keep>
bench::LightmapTruth subset(const bench::LightmapTruth& truth, Keep keep) {
  bench::LightmapTruth out;
  out.irradiance.resize(truth.irradiance.size());
  for (std::size_t i = 0; i < truth.texels.size(); ++i) {
    if (!keep(truth.texels[i].col, truth.texels[i].row)) continue;
    out.texels.push_back(truth.texels[i]);
    for (std::size_t s = 0; s < truth.irradiance.size(); ++s)
      out.irradiance[s].push_back(truth.irradiance[s][i]);
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: lightmap_accuracy DEM_DIR [--dem FILE]... [--size N] "
                         "[--stride S] [--samples K] [--directions D]... [--check RMS]\n");
    return 1;
  }
  std::vector<std::string> dems;
  std::vector<int> directions;
  int size = 256, stride = 8, samples = 1024, bounces = 2;
  double check = 0;
  bool perState = false;
  for (int i = 2; i < argc; ++i) {
    const bool more = i + 1 < argc;
    if (!std::strcmp(argv[i], "--dem") && more) dems.push_back(argv[++i]);
    else if (!std::strcmp(argv[i], "--size") && more) size = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--stride") && more) stride = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--samples") && more) samples = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--directions") && more) directions.push_back(std::stoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--check") && more) check = std::stod(argv[++i]);
    else if (!std::strcmp(argv[i], "--bounces") && more) bounces = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--per-state")) perState = true;
    else {
      std::fprintf(stderr, "lightmap_accuracy: unknown or incomplete option '%s'\n", argv[i]);
      return 1;
    }
  }
  if (dems.empty())
    dems = {"bigtujunga_utm11_30m.tif", "N46E008.tif", "N44W072.hgt", "N49W123.tif",
            "svalbard_longyearbyen_20m.tif", "colorado_front_range_srtm3.asc"};
  if (directions.empty()) directions = check > 0 ? std::vector<int>{16} : std::vector<int>{8, 16, 32, 64};
  const std::vector<InterreflectionMode> forms =
      check > 0 ? std::vector<InterreflectionMode>{InterreflectionMode::kNeighbourhood}
                : std::vector<InterreflectionMode>{InterreflectionMode::kNone,
                                                   InterreflectionMode::kNeighbourhood,
                                                   InterreflectionMode::kLocal};
  ThreadPool pool(2);
  const auto states = bench::scoredLightings();
  reference::PathTracerOptions options;
  options.sky_samples = samples;
  options.bounces = bounces;
  bool failed = false;
  std::printf("| DEM (%d^2 crop) | directions | form | sun horizon | lighting | rel. RMS | "
              "sub-grids | p99 rel. | truth noise |\n|---|---|---|---|---|---|---|---|---|\n",
              size);
  for (const std::string& name : dems) {
    const std::filesystem::path path = std::filesystem::path(argv[1]) / name;
    if (!std::filesystem::exists(path)) {
      std::fprintf(stderr, "lightmap_accuracy: %s\n", test::demMissing(path).c_str());
      if (test::inCi()) failed = true;
      else std::printf("skipped: %s\n", name.c_str());
      continue;
    }
    const geo::Terrain t = geo::readTerrain(path.string());
    const int w = std::min(size, t.field.width()), h = std::min(size, t.field.height());
    const Heightfield f =
        t.field.crop((t.field.width() - w) / 2, (t.field.height() - h) / 2, w, h);
    const bench::LightmapTruth truth =
        bench::traceTruth(f, bench::evaluationTexels(f, stride, 16), states, options, pool);
    std::fprintf(stderr, "lightmap_accuracy: %s: %zu texels traced in %.1f s\n", name.c_str(),
                 truth.texels.size(), truth.seconds);
    for (int d : directions) {
      HorizonOptions o;
      o.directions = d;
      const auto sweep = makeHorizonMethod("sweep");
      const LightingGeometry g(f, sweep->compute(f, o, pool), pool);
      double sunSeconds = 0;
      const auto own = bench::sunHorizons(*sweep, f, o, states, pool, &sunSeconds);
      std::fprintf(stderr, "lightmap_accuracy: %s: a sun's own horizon in %.1f ms\n",
                   name.c_str(), 1e3 * sunSeconds);
      for (const bool ownSun : check > 0 ? std::vector<bool>{true} : std::vector<bool>{false, true})
      for (InterreflectionMode form : forms) {
        const std::string formName(interreflectionName(form));
        const char* sunName = ownSun ? "own" : "interpolated";
        const auto& sunPlanes = ownSun ? own : std::vector<std::vector<float>>{};
        const bench::LightmapError e =
            bench::scoreLightmap(g, truth, states, form, pool, sunPlanes);
        double lo = 1, hi = 0;
        for (int q = 0; q < 4; ++q) {
          const auto part = subset(truth, [&](int c, int r) {
            return ((c - 16) / stride) % 2 == q % 2 && ((r - 16) / stride) % 2 == q / 2;
          });
          const double rms = bench::scoreLightmap(g, part, states, form, pool, sunPlanes).rms;
          lo = std::min(lo, rms);
          hi = std::max(hi, rms);
        }
        std::printf("| %s | %d | %s | %s | all | %.4f | %.4f to %.4f | %.4f | %.4f |\n",
                    name.c_str(), d, formName.c_str(), sunName, e.rms, lo, hi, e.p99,
                    truth.noise);
        if (check > 0 && e.rms > check) failed = true;
        for (std::size_t s = 0; perState && s < states.size(); ++s) {
          bench::LightmapTruth one;
          one.texels = truth.texels;
          one.irradiance = {truth.irradiance[s]};
          const std::vector<std::vector<float>> oneSun =
              ownSun ? std::vector<std::vector<float>>{own[s]} : std::vector<std::vector<float>>{};
          const bench::LightmapError es =
              bench::scoreLightmap(g, one, {states[s]}, form, pool, oneSun);
          std::printf("| %s | %d | %s | %s | %s | %.4f | | %.4f | |\n", name.c_str(), d,
                      formName.c_str(), sunName, states[s].name.c_str(), es.rms, es.p99);
        }
        std::fflush(stdout);
      }
    }
  }
  return failed ? 1 : 0;
}
