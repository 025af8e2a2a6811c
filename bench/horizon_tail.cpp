// horizon_tail: the sweep's horizon error, its tail included, against the exact reference
// (referenceHorizon: every grid-line crossing plus quarter-cell steps, full distance, the
// first sample one cell out along the major axis as docs/design.md states) on every real DEM
// (target p95 <= 0.1 and p99 <= 0.25 degrees at 16 directions).
//   horizon_tail DEM_DIR [--dem FILE]... [--size N] [--stride S] [--directions D]
//                [--method NAME] [--check P95,P99]
// Each DEM: its central N x N samples (default 512, the whole raster where smaller), horizons
// by the method (default sweep, no curvature), scored at every S-th texel (default 3) of the
// interior (2 or more texels from the raster's edge) and at every texel of the outer two
// rows and columns, in all D directions (default 16); voids are left out. Prints median, p95,
// p99 and max |error| in degrees per DEM, and the method's wall time on 2 threads; on stderr,
// where each maximum lies.
// --check P95,P99: exits 1 unless every DEM's interior and border are within both (the
// ctest horizon_tail_target; the targets are 0.1,0.25).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "dem_path.h"
#include "engine/horizon.h"
#include "geo/raster_io.h"

using namespace terralux;

namespace {

double percentileOf(std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

// The texel and direction of a part's largest error, with both angles (degrees).
struct Worst {
  double error = -1, method = 0, truth = 0, azimuth = 0;
  int column = 0, row = 0;
};

struct Errors {
  std::vector<double> interior, border;
  Worst worstInterior, worstBorder;
};

// |method - reference| in degrees at the scored texels.
Errors score(const Heightfield& f, const HorizonField& h, const HorizonOptions& o, int stride,
             Executor& pool) {
  const int w = f.width(), ht = f.height();
  auto isBorder = [&](int c, int r) { return c < 2 || r < 2 || c >= w - 2 || r >= ht - 2; };
  std::vector<std::pair<int, int>> texels;
  for (int r = 0; r < ht; ++r)
    for (int c = 0; c < w; ++c)
      if (!f.isVoid(c, r) && (isBorder(c, r) || (c % stride == 0 && r % stride == 0)))
        texels.emplace_back(c, r);
  const std::size_t n = texels.size() * static_cast<std::size_t>(o.directions);
  std::vector<double> err(n), truths(n);
  pool.parallelFor(texels.size(), [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i)
      for (int k = 0; k < o.directions; ++k) {
        const auto [c, r] = texels[i];
        const std::size_t j = i * o.directions + k;
        truths[j] = referenceHorizon(f, c, r, h.azimuth(k), o);
        err[j] = std::fabs(h.at(k, c, r) - truths[j]) * 180 / M_PI;
      }
  });
  Errors e;
  for (std::size_t i = 0; i < texels.size(); ++i) {
    const auto [c, r] = texels[i];
    const bool border = isBorder(c, r);
    auto& to = border ? e.border : e.interior;
    to.insert(to.end(), err.begin() + static_cast<std::ptrdiff_t>(i * o.directions),
              err.begin() + static_cast<std::ptrdiff_t>((i + 1) * o.directions));
    Worst& worst = border ? e.worstBorder : e.worstInterior;
    for (int k = 0; k < o.directions; ++k) {
      const std::size_t j = i * o.directions + k;
      if (err[j] > worst.error)
        worst = {err[j],
                 h.at(k, c, r) * 180 / M_PI,
                 truths[j] * 180 / M_PI,
                 h.azimuth(k) * 180 / M_PI,
                 c,
                 r};
    }
  }
  return e;
}

struct Tail {
  double p95, p99;
};

Tail printRow(const std::string& dem, const char* part, std::vector<double> v, double seconds) {
  const double mx = v.empty() ? 0 : *std::max_element(v.begin(), v.end());
  const double median = percentileOf(v, 0.5), p95 = percentileOf(v, 0.95),
               p99 = percentileOf(v, 0.99);
  std::printf("| %s | %s | %zu | %.4f | %.4f | %.4f | %.3f | %.3f |\n", dem.c_str(), part, v.size(),
              median, p95, p99, mx, seconds);
  return {p95, p99};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: horizon_tail DEM_DIR [--dem FILE]... [--size N] [--stride S] "
                 "[--directions D] [--method NAME]\n");
    return 1;
  }
  std::vector<std::string> dems;
  int size = 512, stride = 3;
  HorizonOptions o;
  std::string method = "sweep";
  Tail check{0, 0};
  for (int i = 2; i < argc; ++i) {
    const bool more = i + 1 < argc;
    if (!std::strcmp(argv[i], "--dem") && more)
      dems.push_back(argv[++i]);
    else if (!std::strcmp(argv[i], "--size") && more)
      size = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--stride") && more)
      stride = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--directions") && more)
      o.directions = std::stoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--method") && more)
      method = argv[++i];
    else if (!std::strcmp(argv[i], "--check") && more) {
      if (std::sscanf(argv[++i], "%lf,%lf", &check.p95, &check.p99) != 2 || check.p95 <= 0 ||
          check.p99 <= 0) {
        std::fprintf(stderr, "horizon_tail: --check wants P95,P99 in degrees, got '%s'\n", argv[i]);
        return 1;
      }
    } else if (!std::strcmp(argv[i], "--truth-step") && more)
      o.reference_step = std::stod(argv[++i]);
    else {
      std::fprintf(stderr, "horizon_tail: unknown or incomplete option '%s'\n", argv[i]);
      return 1;
    }
  }
  if (dems.empty())
    dems = {"bigtujunga_utm11_30m.tif",
            "N46E008.tif",
            "N44W072.hgt",
            "N49W123.tif",
            "svalbard_longyearbyen_20m.tif",
            "colorado_front_range_srtm3.asc"};
  const auto m = makeHorizonMethod(method);
  ThreadPool pool(2);
  bool failed = false;
  std::printf(
      "| DEM (%d^2 crop), %s, %d directions | texels | errors | median | p95 | p99 | "
      "max | %s s |\n|---|---|---|---|---|---|---|---|\n",
      size, method.c_str(), o.directions, method.c_str());
  for (const std::string& name : dems) {
    const std::filesystem::path path = std::filesystem::path(argv[1]) / name;
    if (!std::filesystem::exists(path)) {
      std::fprintf(stderr, "horizon_tail: %s\n", test::demMissing(path).c_str());
      if (test::inCi())
        failed = true;
      else
        std::printf("skipped: %s\n", name.c_str());
      continue;
    }
    const geo::Terrain t = geo::readTerrain(path.string());
    const int w = std::min(size, t.field.width()), h = std::min(size, t.field.height());
    Heightfield f = t.field.crop((t.field.width() - w) / 2, (t.field.height() - h) / 2, w, h);
    const auto start = std::chrono::steady_clock::now();
    const HorizonField horizons = m->compute(f, o, pool);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const Errors e = score(f, horizons, o, stride, pool);
    struct Part {
      const char* name;
      const std::vector<double>* errors;
      const Worst* worst;
    };
    for (const Part& p : {Part{"interior", &e.interior, &e.worstInterior},
                          Part{"border", &e.border, &e.worstBorder}}) {
      const char* part = p.name;
      const Tail tail = printRow(name, part, *p.errors, seconds);
      if (p.worst->error >= 0)
        std::fprintf(stderr,
                     "horizon_tail: %s %s: max at column %d, row %d, azimuth %.2f: %s %.3f, "
                     "reference %.3f degrees\n",
                     name.c_str(), part, p.worst->column, p.worst->row, p.worst->azimuth,
                     method.c_str(), p.worst->method, p.worst->truth);
      if (check.p95 > 0 && (tail.p95 > check.p95 || tail.p99 > check.p99)) {
        std::fprintf(stderr, "horizon_tail: %s %s: p95 %.4f, p99 %.4f over %.4f, %.4f\n",
                     name.c_str(), part, tail.p95, tail.p99, check.p95, check.p99);
        failed = true;
      }
    }
    std::fflush(stdout);
  }
  return failed ? 1 : 0;
}
