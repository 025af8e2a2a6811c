// peer_score: GRASS r.horizon, SAGA's sky view factor and terralux-bake, run as whole
// processes on the speed-accuracy chart's crops, scored against the chart's truth with its
// statistics (chart_truth.h), as rows of docs/speed-accuracy.csv. bench/speed_accuracy.sh
// runs the tools (bench/peers_chart.sh); this program does the rest:
//   peer_score crops DEM_DIR OUT_DIR      the chart's terrains as OUT_DIR/t<i>.tif (Float32,
//                                         no CRS: grid azimuths, as the truth's)
//   peer_score score DEM_DIR MANIFEST CSV scores each output listed in MANIFEST (tab-separated:
//                                         terrain index, family, config, directions, seconds,
//                                         kind grass|horizon|svf, path), replaces the CSV's
//                                         rows of those families, prints the comparison table
//   peer_score plane OUT.tif              a 64 x 64 plane (30 m, 20 deg, rising towards 30 deg)
//   peer_score check-plane GRASS_DIR      r.horizon's maps of that plane, converted, against the
//                                         exact horizon atan(tan 20 cos(phi - 30)) on the four
//                                         axes; exit 1 over 0.01 degrees
// In `score`, terralux's sweep at 4 to 128 directions is timed in this process (2 threads,
// median of 3) and scored, so each peer's time has a terralux configuration of the same run
// to be divided by: the one nearest in mean error among those at least as accurate (the sweep
// is the chart's Pareto front), as well as terralux-bake's whole process at the same
// directions.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "chart_truth.h"
#include "engine/horizon_methods.h"
#include "engine/lighting_geometry.h"
#include "engine/math.h"
#include "geo/raster_io.h"
#include "peer_import.h"

namespace {

using namespace terralux;
constexpr double kPlaneSlopeDeg = 20, kPlaneAspectDeg = 30, kPlaneBoundDeg = 0.01;

struct Entry {
  int terrain = 0;
  std::string family, config, kind, path;
  int directions = 0;
  double seconds = 0;
  bench::ErrorStats horizon{NAN, NAN}, svf{NAN, NAN};
};

struct SweepPoint {
  int directions;
  double seconds;
  bench::ErrorStats horizon, svf;
};

double median3(const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < 3; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[1];
}

geo::Georeference localGrid(const Heightfield& f) {
  geo::Georeference g;
  g.geotransform = {0, f.dx(), 0, f.height() * f.dy(), 0, -f.dy()};
  return g;
}

void writeDem(const std::string& path, const Heightfield& f) {
  geo::WriteOptions o;
  o.creation_options = {"COMPRESS=NONE"};  // every tool reads it the same way
  geo::writeGeoTiff(path, f.width(), f.height(), {f.heights()}, {"height"}, localGrid(f), o);
}

int crops(const std::string& demDir, const std::string& outDir) {
  std::vector<std::pair<std::string, Heightfield>> terrains;
  if (!bench::chartTerrains(demDir, terrains)) return 1;
  for (std::size_t i = 0; i < terrains.size(); ++i) {
    const std::string path = outDir + "/t" + std::to_string(i) + ".tif";
    writeDem(path, terrains[i].second);
    std::printf("%s\t%s\n", path.c_str(), terrains[i].first.c_str());
  }
  return 0;
}

Heightfield plane() {
  Heightfield f(64, 64, 30, 30);
  const double s = std::tan(radians(kPlaneSlopeDeg)), a = radians(kPlaneAspectDeg);
  for (int r = 0; r < f.height(); ++r)
    for (int c = 0; c < f.width(); ++c)
      f.set(c, r, static_cast<float>(100 + s * (std::sin(a) * c * f.dx() -
                                                std::cos(a) * r * f.dy())));
  return f;
}

int checkPlane(const std::string& grassDir) {
  const HorizonField h = bench::importGrassHorizons(grassDir);
  const double s = std::tan(radians(kPlaneSlopeDeg)), a = radians(kPlaneAspectDeg);
  // [0]: the four axes, where r.horizon's steps land on samples and a plane's horizon is
  // exact whatever the distance (with the plane rising towards 30 degrees their four values
  // differ, so any mirror or quarter turn of the conversion fails); [1]: the others, where
  // its steps fall between samples and it takes the nearest (its own error, up to degrees
  // downhill, where the nearest sample decides; not the conversion's).
  double worst[2] = {0, 0}, sum[2] = {0, 0};
  std::size_t n[2] = {0, 0};
  // 8 cells from the edge: every ray crosses terrain before it leaves the raster.
  for (int k = 0; k < h.directions(); ++k) {
    const double az = degrees(h.azimuth(k));
    const int between = std::fabs(std::remainder(az, 90.0)) > 1e-6;
    for (int r = 8; r < h.height() - 8; ++r)
      for (int c = 8; c < h.width() - 8; ++c) {
        const double exact = std::atan(s * std::cos(h.azimuth(k) - a));
        const double e = std::fabs(degrees(h.at(k, c, r) - exact));
        worst[between] = std::isnan(e) ? INFINITY : std::max(worst[between], e);
        sum[between] += e;
        ++n[between];
      }
  }
  std::printf("GRASS r.horizon on the plane, converted, against the exact horizon: %d directions;"
              " axes mean %.5f, max %.5f deg (bound %.2f); other directions mean %.3f, max %.3f"
              " (GRASS's own error, not bounded)\n",
              h.directions(), sum[0] / static_cast<double>(n[0]), worst[0], kPlaneBoundDeg,
              n[1] ? sum[1] / static_cast<double>(n[1]) : 0.0, worst[1]);
  return n[0] > 0 && worst[0] <= kPlaneBoundDeg ? 0 : 1;
}

std::vector<Entry> readManifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<Entry> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, '\t');) f.push_back(x);
    if (f.size() != 7) throw std::runtime_error(path + ": not 7 fields: " + line);
    Entry e;
    e.terrain = std::stoi(f[0]);
    e.family = f[1];
    e.config = f[2];
    e.directions = std::stoi(f[3]);
    e.seconds = std::stod(f[4]);
    e.kind = f[5];
    e.path = f[6];
    out.push_back(e);
  }
  return out;
}

// The family of a CSV row: the field after the quoted terrain name.
std::string familyOf(const std::string& line) {
  const auto q = line.find("\",", 1);
  if (line.empty() || line[0] != '"' || q == std::string::npos) return "";
  const auto end = line.find(',', q + 2);
  return line.substr(q + 2, end - q - 2);
}

void mergeCsv(const std::string& path, const std::vector<Entry>& entries,
              const std::vector<std::string>& names) {
  std::vector<std::string> lines;
  {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open");
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  if (lines.empty()) throw std::runtime_error(path + ": empty");
  const auto columns = static_cast<std::size_t>(std::count(lines[0].begin(), lines[0].end(), ',')) + 1;
  std::vector<std::string> replaced;
  for (const Entry& e : entries)
    if (std::find(replaced.begin(), replaced.end(), e.family) == replaced.end())
      replaced.push_back(e.family);
  std::ofstream out(path);
  for (const std::string& line : lines)
    if (std::find(replaced.begin(), replaced.end(), familyOf(line)) == replaced.end())
      out << line << '\n';
  // Columns a peer cannot fill (sun, lightmaps, Pareto: the front is terralux's own run's)
  // stay empty.
  auto num = [](double v) {
    if (std::isnan(v)) return std::string();
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  for (const Entry& e : entries) {
    out << '"' << names[e.terrain] << "\"," << e.family << ",\"" << e.config << "\","
        << e.directions << ',' << num(e.seconds) << ',' << num(e.horizon.mean) << ','
        << num(e.horizon.p99) << ',' << num(e.svf.mean) << ',' << num(e.svf.p99);
    out << std::string(columns - 9, ',') << '\n';
  }
}

// The sweep nearest in error among those at least as accurate (the least accurate of them),
// so the ratio never flatters terralux with a less accurate configuration; the most accurate
// if none is.
const SweepPoint& nearest(const std::vector<SweepPoint>& sweeps, double error, bool horizon) {
  auto err = [&](const SweepPoint& s) { return horizon ? s.horizon.mean : s.svf.mean; };
  const SweepPoint* best = nullptr;
  for (const SweepPoint& s : sweeps)
    if (err(s) <= error && (!best || err(s) > err(*best))) best = &s;
  if (best) return *best;
  for (const SweepPoint& s : sweeps)
    if (!best || err(s) < err(*best)) best = &s;
  return *best;
}

int score(const std::string& demDir, const std::string& manifest, const std::string& csv) {
  std::vector<std::pair<std::string, Heightfield>> terrains;
  if (!bench::chartTerrains(demDir, terrains)) return 1;
  std::vector<Entry> entries = readManifest(manifest);
  ThreadPool pool(2);
  std::vector<std::string> names;
  for (const auto& t : terrains) names.push_back(t.first);
  std::printf("| crop | tool | D | horizon mean / p99 (deg) | SVF mean / p99 | seconds | "
              "terralux-bake, same D, seconds | ratio | nearest sweep as accurate (in process) | "
              "its error | seconds | ratio |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t t = 0; t < terrains.size(); ++t) {
    const Heightfield& f = terrains[t].second;
    std::fprintf(stderr, "peer_score: %s: ground truth ...\n", names[t].c_str());
    const bench::Truth truth = bench::groundTruth(f, pool);
    std::vector<SweepPoint> sweeps;
    for (int d : {4, 8, 16, 32, 64, 128}) {
      HorizonOptions o;
      o.directions = d;
      HorizonField h;
      const double secs = median3([&] { h = makeHorizonMethod("sweep")->compute(f, o, pool); });
      const bench::ErrorStats he = bench::horizonError(f, truth, h);
      const LightingGeometry g(f, std::move(h), pool);
      sweeps.push_back({d, secs, he, bench::svfError(f, truth, g.svf)});
      std::fprintf(stderr, "  sweep D=%-3d in process %.4f s  horizon %.3f/%.2f deg  svf %.4f/%.4f\n",
                   d, secs, he.mean, he.p99, sweeps.back().svf.mean, sweeps.back().svf.p99);
    }
    for (Entry& e : entries) {
      if (e.terrain != static_cast<int>(t)) continue;
      if (e.kind == "grass" || e.kind == "horizon") {
        const HorizonField h = e.kind == "grass" ? bench::importGrassHorizons(e.path)
                                                 : bench::importBakeHorizons(e.path);
        if (h.width() != f.width() || h.height() != f.height() || h.directions() != e.directions)
          throw std::runtime_error(e.path + ": not the crop's size or not " +
                                   std::to_string(e.directions) + " directions");
        e.horizon = bench::horizonError(f, truth, h);
      } else if (e.kind == "svf") {
        const bench::Raster r = bench::readRaster(e.path);
        if (r.width != f.width() || r.height != f.height())
          throw std::runtime_error(e.path + ": not the crop's size");
        e.svf = bench::svfError(f, truth, r.bands[0]);
      } else {
        throw std::runtime_error(manifest + ": unknown kind " + e.kind);
      }
      std::fprintf(stderr, "  %-14s %-40s %8.3f s  horizon %.3f/%.2f deg  svf %.4f/%.4f\n",
                   e.family.c_str(), e.config.c_str(), e.seconds, e.horizon.mean, e.horizon.p99,
                   e.svf.mean, e.svf.p99);
    }
    // Each peer against terralux-bake at its directions (the bake of its kind), and against
    // the in-process sweep nearest in error.
    for (const Entry& e : entries) {
      if (e.terrain != static_cast<int>(t) || e.family == "terralux-bake") continue;
      const bool horizon = e.kind == "grass";
      const Entry* bake = nullptr;
      for (const Entry& b : entries)
        if (b.terrain == e.terrain && b.family == "terralux-bake" && b.directions == e.directions &&
            (b.kind == "horizon") == horizon)
          bake = &b;
      const SweepPoint& s = nearest(sweeps, horizon ? e.horizon.mean : e.svf.mean, horizon);
      char bakeCols[64] = "- | -", error[64], sweepError[32];
      if (bake)
        std::snprintf(bakeCols, sizeof bakeCols, "%.3f | %.1fx", bake->seconds,
                      e.seconds / bake->seconds);
      if (horizon) {
        std::snprintf(error, sizeof error, "%.3f / %.2f | -", e.horizon.mean, e.horizon.p99);
        std::snprintf(sweepError, sizeof sweepError, "%.3f deg", s.horizon.mean);
      } else {
        std::snprintf(error, sizeof error, "- | %.4f / %.4f", e.svf.mean, e.svf.p99);
        std::snprintf(sweepError, sizeof sweepError, "%.4f", s.svf.mean);
      }
      std::printf("| %s | %s | %d | %s | %.3f | %s | sweep D=%d | %s | %.4f | %.0fx |\n",
                  names[t].c_str(), e.family.c_str(), e.directions, error, e.seconds, bakeCols,
                  s.directions, sweepError, s.seconds, e.seconds / s.seconds);
    }
  }
  mergeCsv(csv, entries, names);
  std::fprintf(stderr, "peer_score: %zu rows into %s\n", entries.size(), csv.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "crops" && argc == 4) return crops(argv[2], argv[3]);
    if (mode == "score" && argc == 5) return score(argv[2], argv[3], argv[4]);
    if (mode == "plane" && argc == 3) {
      writeDem(argv[2], plane());
      return 0;
    }
    if (mode == "check-plane" && argc == 3) return checkPlane(argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "peer_score: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr,
               "usage: peer_score crops DEM_DIR OUT_DIR | score DEM_DIR MANIFEST CSV | "
               "plane OUT.tif | check-plane GRASS_DIR\n");
  return 2;
}
