// adaptive_quality: does a requested horizon tolerance hold per tile, and what does choosing
// per tile save against the fixed configuration that meets it everywhere?
//   adaptive_quality DEM_DIR [--tolerance DEG]... [--dem FILE]... [--tiles] [--check]
// For each real DEM (a crop of at most 768 x 768): tiles of 128 from a 64-sample apron plus
// the far field (the windowed service's way), directions chosen per tile by planTile. Truth:
// the sweep at 128 directions over the whole crop (0.025 degrees from reference). Error of
// a tile, the tolerance's quantity: mean over every 4th texel and 128 azimuths of
// |max(interpolated, 0) - max(truth, 0)|.
// Fixed as served: every tile at the smallest direction count, with the far field, that met
// the tolerance on all tiles (what a request without a tolerance gets); best fixed: the
// cheaper of that and the same for the near window alone. Ratios: fixed time / adaptive.
// Times: adaptive (planning included) and fixed in turn per tile, median of 5 runs.
// --check: the estimate against the measured error only (no oracle, no timing); exits 1
// unless at least 95 % of tiles meet each tolerance (the ctest adaptive_estimate). A missing
// DEM is skipped, saying which, outside CI and fails the run in CI (the environment's CI set).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/adaptive.h"
#include "engine/far_field.h"
#include "engine/horizon.h"
#include "dem_path.h"
#include "geo/raster_io.h"

namespace {

using namespace terralux;
using Clock = std::chrono::steady_clock;
constexpr int kTile = 128, kApron = 64;
constexpr int kNumChoices = static_cast<int>(kPlanDirections.size());

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }


struct TileResult {
  int directions;
  double estimate, measured, seconds;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: adaptive_quality DEM_DIR [--tolerance DEG]... [--check]\n");
    return 2;
  }
  std::vector<double> tolerances;
  std::vector<std::string> only;  // --dem NAME: just these files of DEM_DIR
  bool check = false, tiles = false;  // --tiles: a line per tile on stderr
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--check")) check = true;
    else if (!std::strcmp(argv[i], "--tolerance") && i + 1 < argc) tolerances.push_back(std::stod(argv[++i]));
    else if (!std::strcmp(argv[i], "--dem") && i + 1 < argc) only.push_back(argv[++i]);
    else if (!std::strcmp(argv[i], "--tiles")) tiles = true;
  }
  if (tolerances.empty()) tolerances = {1.0, 0.5, 0.25};
  const std::filesystem::path dir = argv[1];
  // Mountains throughout, then two with plains or sea beside the mountains.
  std::vector<std::string> dems = {"bigtujunga_utm11_30m.tif",      "N46E008.tif",
                                   "svalbard_longyearbyen_20m.tif", "N44W072.hgt",
                                   "colorado_front_range_srtm3.asc", "N49W123.tif"};
  if (!only.empty()) dems = only;
  ThreadPool pool(2);
  bool ok = true;
  int found = 0;
  std::printf("| DEM | tolerance | tiles within | estimate / measured (median) | directions chosen | far field skipped | adaptive s | fixed as served | s | ratio | best fixed | s | ratio |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& name : dems) {
    const auto path = dir / name;
    if (!std::filesystem::exists(path)) {
      // In CI the shared DEMs are always there: a missing one fails the run (dem_path.h).
      std::printf("%s\n", test::demMissing(path).c_str());
      if (test::inCi()) return 1;
      continue;
    }
    ++found;
    const geo::Terrain t = geo::readTerrain(path.string());
    const int w = std::min(768, t.field.width()), h = std::min(768, t.field.height());
    const Heightfield f = t.field.crop((t.field.width() - w) / 2, (t.field.height() - h) / 2, w, h);
    HorizonOptions truthOptions;
    truthOptions.directions = 128;
    const auto sweep = makeHorizonMethod("sweep");
    const HorizonField truth = sweep->compute(f, truthOptions, pool);
    const HeightPyramid pyramid(f);
    double maxHeight = -INFINITY;
    for (std::size_t i = 0; i < f.size(); ++i)
      if (!f.voidMask()[i]) maxHeight = std::max<double>(maxHeight, f.heights()[i]);
    // Tile (tx, ty): its samples and its near window (the tile grown by the apron).
    struct TileWindow {
      int x0, y0, tw, th, nx0, ny0;
      Heightfield near;
    };
    auto tileWindow = [&](int tx, int ty) {
      const int x0 = tx * kTile, y0 = ty * kTile;
      const int tw = std::min(kTile, w - x0), th = std::min(kTile, h - y0);
      const int nx0 = std::max(0, x0 - kApron), ny0 = std::max(0, y0 - kApron);
      const int nx1 = std::min(w, x0 + tw + kApron), ny1 = std::min(h, y0 + th + kApron);
      return TileWindow{x0, y0, tw, th, nx0, ny0, f.crop(nx0, ny0, nx1 - nx0, ny1 - ny0)};
    };
    FarFieldOptions far;
    far.near_distance = kApron * f.dx();
    auto planFor = [&](const TileWindow& tile, double tol) {
      const FarFieldSource source{&pyramid.levels, double(tile.nx0), double(tile.ny0), 1, far};
      return planTile(tile.near, tile.x0 - tile.nx0, tile.y0 - tile.ny0, tile.tw, tile.th, tol,
                      maxHeight, HorizonOptions{}, &source, &pool);
    };
    const std::vector<HeightLevel> noLevels;
    // One tile at D directions, with the far field or without: its time and its measured error.
    auto runTile = [&](int tx, int ty, int d, bool withFar, double& seconds) {
      const auto [x0, y0, tw, th, nx0, ny0, near] = tileWindow(tx, ty);
      const auto t0 = Clock::now();
      HorizonOptions o;
      o.directions = d;
      const HorizonField hz = nearAndFarHorizons(*sweep, near, x0 - nx0, y0 - ny0, tw, th, nx0,
                                                 ny0, 1, withFar ? pyramid.levels : noLevels,
                                                 far, o, pool);
      seconds = since(t0);
      double sum = 0;
      std::size_t n = 0;
      for (int r = 0; r < th; r += 4)
        for (int c = 0; c < tw; c += 4) {
          if (f.isVoid(x0 + c, y0 + r)) continue;
          const std::size_t texel = static_cast<std::size_t>(r) * tw + c;
          for (int k = 0; k < 128; ++k) {
            const double a = hz.interpolated(2 * kPi * k / 128, texel);
            sum += std::fabs(std::max(a, 0.0) - std::max<double>(truth.at(k, x0 + c, y0 + r), 0.0));
            ++n;
          }
        }
      return n ? degrees(sum / static_cast<double>(n)) : 0.0;
    };
    const int ntx = (w + kTile - 1) / kTile, nty = (h + kTile - 1) / kTile;
    for (double tol : tolerances) {
      std::vector<TileResult> results;
      // The fixed configurations: the most any tile needs, with the far field and without
      // (0: some tile meets the tolerance at no count without it).
      int fixedWithFar = 4, fixedNearOnly = 4;
      int farSkipped = 0;
      double adaptiveSeconds = 0;
      std::vector<int> chosen(kNumChoices, 0);
      for (int ty = 0; ty < nty; ++ty)
        for (int tx = 0; tx < ntx; ++tx) {
          const TileWindow tile = tileWindow(tx, ty);
          const TilePlan plan = planFor(tile, tol);
          double s = 0;
          const double measured =
              plan.horizons ? runTile(tx, ty, plan.directions, plan.far_field, s) : 0;
          results.push_back({plan.directions, plan.estimate_deg, measured, 0});
          farSkipped += plan.horizons && !plan.far_field;
          for (int i = 0; i < kNumChoices; ++i) if (kPlanDirections[i] == plan.directions) ++chosen[i];
          if (check) continue;
          // The oracle: the smallest count that meets the tolerance on this tile, by bisection
          // of the choices (the error falls with the count); 0 if none does.
          auto smallest = [&](bool withFar) {
            double unused;
            if (runTile(tx, ty, kPlanDirections.back(), withFar, unused) > tol) return 0;
            int lo = 0, hi = kNumChoices - 1;
            while (lo < hi) {
              const int mid = (lo + hi) / 2;
              if (runTile(tx, ty, kPlanDirections[mid], withFar, unused) <= tol) hi = mid;
              else lo = mid + 1;
            }
            return kPlanDirections[lo];
          };
          const int withFar = smallest(true);
          fixedWithFar = withFar && fixedWithFar ? std::max(fixedWithFar, withFar) : 0;
          const int nearOnly = fixedNearOnly || tiles ? smallest(false) : 0;
          if (fixedNearOnly) fixedNearOnly = nearOnly ? std::max(fixedNearOnly, nearOnly) : 0;
          if (tiles)
            std::fprintf(stderr,
                         "%s %.2f tile %d,%d: plan %d%s, estimate %.3f, measured %.3f; "
                         "needs %d with the far field, %d without\n",
                         name.c_str(), tol, tx, ty, plan.directions,
                         plan.far_field ? "" : " near only", plan.estimate_deg, measured,
                         withFar, nearOnly);
        }
      // Two fixed configurations: the service's (a count, with the far field, as a request
      // without a tolerance gets on a windowed terrain), and the cheaper of it and the near
      // window alone (the far field costs a quarter of the near sweep).
      const int servedD = fixedWithFar ? fixedWithFar : kPlanDirections.back();
      const bool fixedFar = !fixedNearOnly || (fixedWithFar && fixedWithFar * 1.25 < fixedNearOnly);
      const int fixedD = fixedFar ? servedD : fixedNearOnly;
      // Timing apart from the error measurement: adaptive (planning included) and fixed
      // tile by tile in turn, so that both see the same warm memory; the median of 5 runs.
      std::vector<double> adaptiveRuns(5, 0.0), fixedRuns(5, 0.0), servedRuns(5, 0.0);
      for (int rep = 0; rep < 5 && !check; ++rep) {
        double a = 0, fx = 0, sv = 0;
        for (int ty = 0; ty < nty; ++ty)
          for (int tx = 0; tx < ntx; ++tx) {
            const TileWindow tile = tileWindow(tx, ty);
            const auto t0 = Clock::now();
            const TilePlan plan = planFor(tile, tol);
            a += since(t0);
            double s = 0;
            if (plan.horizons) runTile(tx, ty, plan.directions, plan.far_field, s);
            a += s;
            runTile(tx, ty, fixedD, fixedFar, s);
            fx += s;
            if (fixedFar) {
              sv += s;  // the same configuration
            } else {
              runTile(tx, ty, servedD, true, s);
              sv += s;
            }
          }
        adaptiveRuns[rep] = a;
        fixedRuns[rep] = fx;
        servedRuns[rep] = sv;
      }
      std::sort(adaptiveRuns.begin(), adaptiveRuns.end());
      std::sort(fixedRuns.begin(), fixedRuns.end());
      std::sort(servedRuns.begin(), servedRuns.end());
      adaptiveSeconds = adaptiveRuns[2];
      const double fixedSeconds = fixedRuns[2], servedSeconds = servedRuns[2];
      int within = 0;
      std::vector<double> ratio;
      for (const TileResult& r : results) {
        within += r.measured <= tol;
        if (r.measured > 0) ratio.push_back(r.estimate / r.measured);
      }
      std::sort(ratio.begin(), ratio.end());
      const double frac = static_cast<double>(within) / static_cast<double>(results.size());
      char dist[256] = "";
      for (int i = 0; i < kNumChoices; ++i)
        if (chosen[i]) std::snprintf(dist + std::strlen(dist), sizeof dist - std::strlen(dist), "%s%dx%d", *dist ? ", " : "", chosen[i], kPlanDirections[i]);
      if (check)
        std::printf("| %s (%dx%d) | %.2f deg | %d of %zu (%.0f %%) | %.2f | %s | %d | - | - | - | - | - | - | - |\n",
                    name.c_str(), w, h, tol, within, results.size(), 100 * frac,
                    ratio.empty() ? 0 : ratio[ratio.size() / 2], dist, farSkipped);
      else
      std::printf("| %s (%dx%d) | %.2f deg | %d of %zu (%.0f %%) | %.2f | %s | %d | %.3f | %d | %.3f | %.2fx | %d%s | %.3f | %.2fx |\n",
                  name.c_str(), w, h, tol, within, results.size(), 100 * frac,
                  ratio.empty() ? 0 : ratio[ratio.size() / 2], dist, farSkipped,
                  adaptiveSeconds, servedD, servedSeconds, servedSeconds / adaptiveSeconds,
                  fixedD, fixedFar ? "" : ", near only", fixedSeconds,
                  fixedSeconds / adaptiveSeconds);
      std::fflush(stdout);
      if (frac < 0.95) ok = false;
    }
  }
  if (!found) {
    std::printf("skipped: no DEM in %s\n", dir.c_str());
    return 0;
  }
  return check && !ok ? 1 : 0;
}
