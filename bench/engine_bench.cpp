// Throughput of the engine: horizons (texel-directions per second) and relighting from cached
// horizons (texels per second). Run: build/bench/engine_bench (see docs/accuracy-and-speed.md).
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "engine/far_field.h"
#include "engine/horizon.h"
#include "engine/lighting_geometry.h"
#include "engine/lightmap.h"
#include "engine/relight_reference.h"
#include "engine/sky.h"
#include "engine/terrain_edit.h"
#include "engine/terrain_generator.h"

namespace terralux {
namespace {

const Heightfield& terrain(int size) {
  static std::map<int, std::unique_ptr<Heightfield>> cache;
  auto& slot = cache[size];
  if (!slot) {
    TerrainSpec spec;
    spec.width = spec.height = size;
    slot = std::make_unique<Heightfield>(generateTerrain(spec));
  }
  return *slot;
}

// args: size, threads. 16 directions, full distance.
void BM_HorizonSweep(benchmark::State& state) {
  const Heightfield& f = terrain(static_cast<int>(state.range(0)));
  ThreadPool pool(static_cast<int>(state.range(1)));
  const auto method = makeHorizonMethod("sweep");
  HorizonOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(method->compute(f, o, pool));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.size()) * o.directions);
  state.counters["threads"] = static_cast<double>(state.range(1));
}

// args: size, threads, radius (cells of the 30 m demo terrain): the radius-limited sweep.
void BM_HorizonSweepRadius(benchmark::State& state) {
  const Heightfield& f = terrain(static_cast<int>(state.range(0)));
  ThreadPool pool(static_cast<int>(state.range(1)));
  const auto method = makeHorizonMethod("sweep");
  HorizonOptions o;
  o.max_distance = static_cast<double>(state.range(2)) * f.dx();
  for (auto _ : state) benchmark::DoNotOptimize(method->compute(f, o, pool));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.size()) * o.directions);
}

// The far field of one 256 x 256 tile in the middle of a 2048 x 2048 terrain (straight rays,
// beyond 64 samples, 16 directions, curvature), one thread: per tile. Geodesic rays, which
// need GeographicLib, are timed beside these by bench/far_field_geodesy.
void BM_FarFieldTile(benchmark::State& state) {
  const Heightfield& f = terrain(2048);
  const HeightPyramid pyramid(f);
  std::vector<HeightLevel> levels{{&f, 1}};
  levels.insert(levels.end(), pyramid.levels.begin(), pyramid.levels.end());
  const Heightfield window = f.crop(896, 896, 256, 256);
  HorizonOptions o;
  o.curvature = true;
  FarFieldOptions far;
  far.near_distance = 64 * f.dx();
  HorizonField h(o.directions, 256, 256);
  for (int k = 0; k < o.directions; ++k) h.setAzimuth(k, 2 * kPi * k / o.directions);
  InlineExecutor one;
  for (auto _ : state) addFarField(h, window, 896, 896, 1, levels, far, o, one);
  state.SetItemsProcessed(state.iterations());
}

// The reference costs O(distance) per texel-direction: it is timed on every 32nd row and
// column (full-distance rays from each), and reported per texel-direction like the others.
void BM_HorizonReference(benchmark::State& state) {
  const Heightfield& f = terrain(static_cast<int>(state.range(0)));
  ThreadPool pool(static_cast<int>(state.range(1)));
  HorizonOptions o;
  constexpr int kStride = 32;
  const int rows = (f.height() + kStride - 1) / kStride, cols = (f.width() + kStride - 1) / kStride;
  std::vector<float> out(static_cast<std::size_t>(rows) * cols * o.directions);
  for (auto _ : state) {
    pool.parallelFor(static_cast<std::size_t>(rows), [&](std::size_t r0, std::size_t r1) {
      for (std::size_t r = r0; r < r1; ++r)
        for (int c = 0; c < cols; ++c)
          for (int k = 0; k < o.directions; ++k)
            out[(r * cols + c) * o.directions + k] = static_cast<float>(referenceHorizon(
                f, c * kStride, static_cast<int>(r) * kStride, 2 * kPi * k / o.directions, o));
    });
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(rows) * cols * o.directions);
}

void BM_HorizonScan(benchmark::State& state) {
  const Heightfield& f = terrain(static_cast<int>(state.range(0)));
  ThreadPool pool(static_cast<int>(state.range(1)));
  const auto method = makeHorizonMethod("scan");
  HorizonOptions o;  // 32 cells
  for (auto _ : state) benchmark::DoNotOptimize(method->compute(f, o, pool));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.size()) * o.directions);
}

// The lighting geometry of the size^2 demo terrain with `directions` directions (cached).
const LightingGeometry& relightGeometry(int size, int directions, Executor& pool) {
  static std::map<std::pair<int, int>, std::unique_ptr<LightingGeometry>> cache;
  auto& g = cache[{size, directions}];
  if (!g) {
    const Heightfield& f = terrain(size);
    HorizonOptions o;
    o.directions = directions;
    g = std::make_unique<LightingGeometry>(f, makeHorizonMethod("sweep")->compute(f, o, pool),
                                           pool);
  }
  return *g;
}

// A full lightmap from cached horizons: sun with soft shadows, Preetham sky, neighbourhood
// interreflection. args: size, threads, normal table (0/1), directions; reference (0/1):
// relight, or relightReference (the computation before the one-pass relight), so
// that before and after are timed in one run of one binary.
void BM_Relight(benchmark::State& state) {
  ThreadPool pool(static_cast<int>(state.range(1)));
  const LightingGeometry& g =
      relightGeometry(static_cast<int>(state.range(0)), static_cast<int>(state.range(3)), pool);
  const bool reference = state.range(4) != 0;
  LightingParams p;
  p.normal_table = state.range(2) != 0;
  int minute = 0;
  Lightmap out;
  for (auto _ : state) {
    p.sun_azimuth = radians(120 + (minute++ % 60));  // a new time of day each frame
    if (reference)
      relightReference(g, p, pool, out);
    else
      relight(g, p, pool, out);
    benchmark::DoNotOptimize(out.irradiance.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(g.texels()));
  state.counters["directions"] = static_cast<double>(state.range(3));
}

// The relight with the sun's own horizon (LightingParams::sun_horizon), 1024^2, 16
// directions, 2 threads, normal table: args[0] = 0 the relight alone from a plane swept
// once (what a relight reads: one plane instead of two), 1 the plane swept each frame as
// well (the sweep along the sun's azimuth, then the relight).
void BM_RelightOwnSun(benchmark::State& state) {
  ThreadPool pool(2);
  const LightingGeometry& g = relightGeometry(1024, 16, pool);
  const Heightfield& f = terrain(1024);
  const auto sweep = makeHorizonMethod("sweep");
  const bool sweepEachFrame = state.range(0) != 0;
  LightingParams p;
  p.normal_table = true;
  p.sun_azimuth = radians(121.5);
  std::vector<float> own = sweep->computeAlong(f, HorizonOptions{}, p.sun_azimuth, pool);
  int minute = 0;
  Lightmap out;
  for (auto _ : state) {
    if (sweepEachFrame) {
      p.sun_azimuth = radians(120 + (minute++ % 60) + 0.5);
      own = sweep->computeAlong(f, HorizonOptions{}, p.sun_azimuth, pool);
    }
    p.sun_horizon = own;
    relight(g, p, pool, out);
    benchmark::DoNotOptimize(out.irradiance.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(g.texels()));
}

// A crater (radius args[1] samples, 100 m deep) in the middle of a size^2 level, 2 threads:
// the level's lighting geometry computed again in full (args[2] = 0), or brought up to date
// by updateGeometry from the geometry before the edit (args[2] = 1).
void BM_GeometryAfterEdit(benchmark::State& state) {
  const Heightfield& f = terrain(static_cast<int>(state.range(0)));
  const int r = static_cast<int>(state.range(1));
  ThreadPool pool(2);
  HorizonOptions o;
  const auto sweep = makeHorizonMethod("sweep");
  const LightingGeometry before(f, sweep->compute(f, o, pool), pool);
  HeightEdit e;
  e.mode = EditMode::kAdd;
  const int c = f.width() / 2;
  e.rect = {c - r, c - r, c + r + 1, c + r + 1};
  e.values = {-100};
  const Heightfield after = applyEdit(f, e);
  const SampleRect dirty = changedSamples(f, after);
  for (auto _ : state) {
    if (state.range(2) == 0)
      benchmark::DoNotOptimize(LightingGeometry(after, sweep->compute(after, o, pool), pool));
    else
      benchmark::DoNotOptimize(updateGeometry(before, after, dirty, o, pool));
  }
  state.counters["incremental"] = static_cast<double>(state.range(2));
}

// What the sky model and the interreflection form cost in a relight (1024^2, 16 directions,
// 2 threads). args: sky (0 clear, 1 CIE overcast, 2 uniform), interreflection (0 none,
// 1 neighbourhood, 2 local), reference (0 relight, 1 relightReference).
void BM_RelightSkyAndBounce(benchmark::State& state) {
  ThreadPool pool(2);
  const LightingGeometry& g = relightGeometry(1024, 16, pool);
  LightingParams p;
  const SkyModelKind skies[] = {SkyModelKind::kClear, SkyModelKind::kOvercast,
                                SkyModelKind::kUniform};
  const InterreflectionMode bounces[] = {InterreflectionMode::kNone,
                                         InterreflectionMode::kNeighbourhood,
                                         InterreflectionMode::kLocal};
  p.sky_params.model = skies[state.range(0)];
  p.interreflection = bounces[state.range(1)];
  const bool reference = state.range(2) != 0;
  Lightmap out;
  for (auto _ : state) {
    if (reference)
      relightReference(g, p, pool, out);
    else
      relight(g, p, pool, out);
    benchmark::DoNotOptimize(out.irradiance.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(g.texels()));
}

// Interreflection with a tolerance (1024^2, 16 directions, 2 threads, neighbourhood form).
// args: relief (m; the fractal's 2200 m scaled), tolerance (per mille; 0: always computed).
// Where the bound is within the tolerance the bounce is left out, and the bound's pass is
// what remains of its cost.
void BM_RelightInterreflectionTolerance(benchmark::State& state) {
  ThreadPool pool(2);
  static std::map<int, std::unique_ptr<LightingGeometry>> geometries;
  auto& g = geometries[static_cast<int>(state.range(0))];
  if (!g) {
    TerrainSpec spec;
    spec.width = spec.height = 1024;
    spec.relief = static_cast<double>(state.range(0));
    const Heightfield f = generateTerrain(spec);
    g = std::make_unique<LightingGeometry>(
        f, makeHorizonMethod("sweep")->compute(f, HorizonOptions{}, pool), pool);
  }
  LightingParams p;
  p.interreflection_tolerance = state.range(1) / 1000.0;
  Lightmap out;
  for (auto _ : state) {
    relight(*g, p, pool, out);
    benchmark::DoNotOptimize(out.irradiance.data());
  }
  state.counters["bound"] = out.interreflection_bound;
  state.counters["skipped"] = out.interreflection_skipped;
}

BENCHMARK(BM_RelightInterreflectionTolerance)->ArgsProduct({{22, 2200}, {0, 10}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RelightOwnSun)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RelightSkyAndBounce)->ArgsProduct({{0, 1, 2}, {0, 1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GeometryAfterEdit)->Args({1024, 8, 0})->Args({1024, 8, 1})->Args({1024, 32, 1})
    ->Args({2048, 8, 0})->Args({2048, 8, 1})->Iterations(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HorizonSweep)->Args({1024, 1})->Args({1024, 2})->Args({4096, 1})->Args({4096, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_HorizonSweepRadius)->Args({1024, 1, 100})->Args({1024, 1, 333})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_FarFieldTile)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HorizonReference)->Args({1024, 1})->Args({1024, 2})->Args({4096, 1})
    ->Args({4096, 2})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_HorizonScan)->Args({1024, 1})->Args({1024, 2})->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Relight)->ArgsProduct({{1024}, {1}, {0}, {16}, {0, 1}})
    ->ArgsProduct({{1024}, {2}, {0, 1}, {16}, {0, 1}})->ArgsProduct({{1024}, {2}, {1}, {8}, {0, 1}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace terralux

BENCHMARK_MAIN();
