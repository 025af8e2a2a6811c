// sweep: horizons along one azimuth for every sample in O(texels) (Timonen and Westerholm
// 2010; Barrett 2011).
//
// The grid is walked along parallel lines in the direction of view, one sample per crossing
// of a column or row line (where the bilinear surface is linear along the grid line, so the
// sample is exact, and where its kinks are). Walking a line from its far end, a stack keeps
// the upper convex hull (sweep_hull.h) of the samples seen so far; each sample is pushed and
// popped at most once; where the CPU has AVX2, four neighbouring lines are walked at once,
// one per vector lane (sweep_walk_lanes.cpp). A texel lies between two lines one cell apart:
// its far field (beyond the near march, sweepNearSteps) is the blend of what the two lines
// see from its column, by its distance to each, each from the texel's own height moved onto
// the line (exact on planes); its near field, where half a cell sideways is a large change
// of azimuth, is marched exactly along its own ray, parabola tops between kinks included
// (sweep_near_field.cpp).
//
// Curvature is exact: heights become h(s) - drop s^2, s increasing along the view; the best
// hull point is unchanged for the texel at s0 and the true slope is the transformed one plus
// 2 drop s0 (= s0 / R_eff).
#include <atomic>
#include <cmath>
#include <memory>
#include <vector>

#include "engine/horizon_methods.h"
#include "engine/sweep_layout.h"
#include "engine/sweep_lines.h"

namespace terralux::detail {

namespace {

std::atomic<SweepKernels> chosenKernels{SweepKernels::kBest};

bool avx2() {
#if TERRALUX_SWEEP_AVX2
  static const bool has = __builtin_cpu_supports("avx2");
  return has && chosenKernels.load(std::memory_order_relaxed) != SweepKernels::kPortable;
#else
  return false;
#endif
}

bool avx512() {
#if TERRALUX_SWEEP_AVX2
  static const bool has = __builtin_cpu_supports("avx512f") &&
                          __builtin_cpu_supports("avx512vl") &&
                          __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq");
  return has && avx2() && chosenKernels.load(std::memory_order_relaxed) == SweepKernels::kBest;
#else
  return false;
#endif
}

FinishKernel finishKernel() {
  return avx512() ? FinishKernel::kAvx512 : avx2() ? FinishKernel::kAvx2 : FinishKernel::kPortable;
}

constexpr float kNone = kNoHorizonSlope;
constexpr int kNearSteps = kSweepNearSteps;  // the longest march; sweepNearSteps(m) per direction

// Columns of points held back before they join the hull (up to kNearSteps).
constexpr int kRing = 32;
static_assert(kRing > kNearSteps && (kRing & (kRing - 1)) == 0);

// A thread's scratch for walking lines, kept across calls (no allocation per line).
struct WalkScratch {
  SweepHull hull{0};
  Pending ring[kRing];
  void reserve(std::size_t capacity) {
    if (hull.capacity() < capacity) hull = SweepHull(capacity);
  }
};

// Line k of one direction, walked from its far end: fills fromBelow / fromAbove with the
// far-field slope it sees from each column it crosses, from the points `nearSteps` or more
// columns ahead (the march covers the rest). Four lines at once: walkFourLines.
[[gnu::always_inline]] inline void walkLine(const float* grid, int na, int nb, double m,
                                            const ColumnTable& col, int nearSteps, long k,
                                            float* fromBelow, float* fromAbove, WalkScratch& w) {
  const std::size_t sna = static_cast<std::size_t>(na);
  int aLo, aHi;
  if (!lineColumns(na, nb, m, k, k, aLo, aHi)) return;
  SweepHull& hull = w.hull;
  hull.clear();
  for (auto& p : w.ring) p.count = 0;
  for (int a = aHi; a >= aLo; --a) {
    // The hull holds the points nearSteps or more columns ahead, no nearer.
    if (a + nearSteps <= aHi) {
      const Pending& far = w.ring[(a + nearSteps) & (kRing - 1)];
      for (int i = far.count - 1; i >= 0; --i) hull.push(far.s[i], far.z[i]);
    }
    Pending& p = w.ring[a & (kRing - 1)];
    p.count = 0;
    double z;
    int b0;
    bool onGrid;
    if (lineSample(grid, sna, nb, col, k, a, z, b0, onGrid)) {
      double slope, inv;  // nothing seen: the slopes stay kNone
      if (hull.bestSlope(col.s[a], z, slope, inv))
        storeTexelSlopes(grid, fromBelow, fromAbove, sna, nb, col, a, b0, slope, inv);
      if (onGrid) p.add(col.s[a], z);
    }
    addCrossing(grid, sna, nb, col, k, a, p);
  }
}

// The whole-grid walk, compiled twice: portable, and for AVX2 (picked at run time, see
// avx2()).
void walkLinePortable(const float* grid, int na, int nb, double m, const ColumnTable& col,
                      int nearSteps, long k, float* fromBelow, float* fromAbove, WalkScratch& w) {
  walkLine(grid, na, nb, m, col, nearSteps, k, fromBelow, fromAbove, w);
}
#if TERRALUX_SWEEP_AVX2
[[gnu::target("avx2")]] void walkLineWide(const float* grid, int na, int nb, double m,
                                          const ColumnTable& col, int nearSteps, long k,
                                          float* fromBelow, float* fromAbove, WalkScratch& w) {
  walkLine(grid, na, nb, m, col, nearSteps, k, fromBelow, fromAbove, w);
}
#else
constexpr auto walkLineWide = walkLinePortable;
#endif

// Lines [kFirst, kLast] over the executor in groups of four: fourLines(k0) for a whole group
// where the AVX2 kernels run (a walk in four lanes), oneLine(k) for each line of the others.
template <class FourLines, class OneLine>
void walkInGroups(long kFirst, long kLast, bool wide, Executor& executor,
                  const FourLines& fourLines, const OneLine& oneLine) {
  constexpr long kGroup = 4;
  const long groups = (kLast - kFirst + kGroup) / kGroup;
  executor.parallelFor(static_cast<std::size_t>(groups), [&](std::size_t g0, std::size_t g1) {
    for (std::size_t g = g0; g < g1; ++g) {
      const long k0 = kFirst + static_cast<long>(g) * kGroup;
      if (wide && k0 + kGroup - 1 <= kLast)
        fourLines(k0);
      else
        for (long k = k0; k < std::min(k0 + kGroup, kLast + 1); ++k) oneLine(k);
    }
  });
}

// The sweep of every direction, or with `dirty` only the texels that can see those samples.
std::size_t sweep(const Heightfield& f, std::span<const double> azimuths, double drop,
                  double maxDistance, std::span<const std::span<float>> outputs,
                  const SampleRect* dirty, Executor& executor) {
  const int w = f.width(), h = f.height();
  const std::size_t texels = f.size();
  std::size_t finished = 0;
  // Scratch, shared by all directions: the grid in (a, b) order, the two lines' slopes per
  // texel, and a transposed result for the y-major directions.
  // Not zeroed: each is written in full before it is read.
  auto scratch = [&] { return makeBigArray<float>(texels); };
  const auto grid = scratch(), fromBelow = scratch(), fromAbove = scratch();
  std::unique_ptr<float[], BigDeleter> result;
  // Directions grouped by layout, so the grid is rearranged once per layout.
  std::vector<std::size_t> order(azimuths.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto key = [&](std::size_t i) {
    const Layout l = layoutFor(f, azimuths[i]);
    return (l.xMajor ? 0 : 2) + (l.flip ? 1 : 0);
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t x, std::size_t y) { return key(x) < key(y); });
  int gridKey = -1;
  // The same grid by columns, for the four-lane walks (AVX2).
  ColumnGrid byColumn;
  bool byColumnCurrent = false;

  for (std::size_t d : order) {
    const Layout l = layoutFor(f, azimuths[d]);
    const int na = l.na, nb = l.nb;
    const std::size_t sna = static_cast<std::size_t>(na);
    const double m = l.m, step = l.step;
    if (key(d) != gridKey) {
      gridKey = key(d);
      // Heights in (a, b) order, contiguous along a, with the view running towards +a.
      executor.parallelFor(static_cast<std::size_t>(nb), [&](std::size_t b0, std::size_t b1) {
        const auto heights = f.heights();
        for (std::size_t b = b0; b < b1; ++b)
          for (int a = 0; a < na; ++a) {
            const int aa = l.flip ? na - 1 - a : a;
            grid[b * sna + a] = heights[l.xMajor ? f.index(aa, static_cast<int>(b))
                                                 : f.index(static_cast<int>(b), aa)];
          }
      });
      byColumnCurrent = false;
    }
    executor.parallelFor(texels, [&](std::size_t i0, std::size_t i1) {
      std::fill(fromBelow.get() + i0, fromBelow.get() + i1, kNone);
      std::fill(fromAbove.get() + i0, fromAbove.get() + i1, kNone);
    });

    const double spanB = m * (na - 1);
    long kFirst = static_cast<long>(std::floor(-std::max(0.0, spanB))) - 1;
    long kLast = static_cast<long>(std::ceil(nb - std::min(0.0, spanB))) + 1;
    Affected affected;
    if (dirty) {
      affected = affectedBy(*dirty, l, w, h);
      kFirst = std::max(kFirst, affected.kLo);
      kLast = std::min(kLast, affected.kHi);
    }
    // A radius: in major steps, with the reference's allowance for rounding. Shorter than
    // kNearSteps + 1 steps, the texel's own ray covers all of it; no shorter than the line,
    // it is no limit.
    const double radius = maxDistance * (1 + 1e-12), radiusSteps = radius / step;
    const bool limited = radiusSteps < na;
    const bool nearOnly = radiusSteps < kNearSteps + 1;
    // Within a radius too, the march is as long as the direction needs: a step on the axes
    // and the tops' steps on the diagonals, where the lines run through the texels.
    const int nearSteps = sweepNearSteps(m);
    const int block = limited && !nearOnly ? static_cast<int>(radiusSteps) - nearSteps : 0;
    static_assert(kNearSteps >= 1);

    if (kLast >= kFirst) {
      const ColumnTable table(na, m, step, drop);
      const bool wide = avx2();
      if (wide && !byColumnCurrent) {
        byColumn.fill(grid.get(), na, nb, executor);
        byColumnCurrent = true;
      }
      // Each thread's scratch for the single-line walks is kept across calls.
      if (limited) {
        // nearOnly: the near stencil has every vertex within the radius; the lines give the
        // window's cut only (block 0: no hulls).
        walkInGroups(
            kFirst, kLast, wide, executor,
            [&](long k0) {
#if TERRALUX_SWEEP_AVX2
              walkFourLinesLimited(byColumn, na, nb, m, table, nearSteps, k0, radius,
                                   radiusSteps, block, fromBelow.get(), fromAbove.get());
#else
              (void)k0;
#endif
            },
            [&](long k) {
              thread_local LimitedScratch lineScratch;
              lineScratch.reserve(na, block);
              (wide ? walkLineLimitedWide : walkLineLimitedPortable)(
                  grid.get(), na, nb, m, table, nearSteps, k, radius, radiusSteps, block,
                  fromBelow.get(), fromAbove.get(), lineScratch);
            });
      } else {
        walkInGroups(
            kFirst, kLast, wide, executor,
            [&](long k0) {
#if TERRALUX_SWEEP_AVX2
              walkFourLines(byColumn, na, nb, m, table, nearSteps, k0, fromBelow.get(),
                            fromAbove.get());
#else
              (void)k0;
#endif
            },
            [&](long k) {
              thread_local WalkScratch lineScratch;
              lineScratch.reserve(2 * sna);  // column samples and minor crossings
              (wide ? walkLineWide : walkLinePortable)(grid.get(), na, nb, m, table, nearSteps, k,
                                                       fromBelow.get(), fromAbove.get(),
                                                       lineScratch);
            });
      }
    }

    // Per texel: near field, far field, angle; rows land in the output's own layout.
    // Within a radius the march is the whole answer: tops all the way.
    const NearStencil stencil =
        nearOnly ? nearStencil(m, step, drop, kNearSteps + 1, radius, kNearSteps + 1)
                 : nearStencil(m, step, drop, nearSteps, radius);
    // Where lines are blended, the rows whose rays leave the grid sideways within
    // kSweepEdgeSteps march to the edge and take no far field (cutAtEdge).
    std::vector<NearStencil> toEdge;
    if (!limited && nearSteps == kNearSteps) {
      const NearStencil edge = nearStencil(m, step, drop, kSweepEdgeSteps);
      toEdge.resize(static_cast<std::size_t>(nb));
      for (int b = 0; b < nb; ++b)
        if (b + edge.minDb < 0 || b + edge.maxDb > nb - 1)
          toEdge[static_cast<std::size_t>(b)] = cutAtEdge(edge, b, nb);
    }
    // Row b's stencil, and whether it takes the lines' far field.
    auto rowStencil = [&](std::size_t b) -> std::pair<const NearStencil*, bool> {
      if (b < toEdge.size() && !toEdge[b].taps.empty()) return {&toEdge[b], false};
      return {&stencil, true};
    };
    const std::span<float> out = outputs[d];
    const FinishKernel finishBuild = finishKernel();
    if (dirty) {
      // Only the affected texels, written straight to their place in the output.
      std::atomic<std::size_t> count{0};
      executor.parallelFor(static_cast<std::size_t>(nb), [&](std::size_t b0, std::size_t b1) {
        std::vector<float> best(sna), row(sna);
        std::size_t n = 0;
        for (std::size_t b = b0; b < b1; ++b) {
          const auto [aBegin, aEnd] = affected.columns(static_cast<int>(b), m);
          if (aBegin >= aEnd) continue;
          const auto [st, farField] = rowStencil(b);
          finishSweepRow(finishBuild, grid.get(), fromBelow.get(), fromAbove.get(), na, nb,
                         static_cast<int>(b), m, step, drop, *st, farField, aBegin, aEnd, best,
                         row);
          for (int a = aBegin; a < aEnd; ++a) {
            const int aa = l.flip ? na - 1 - a : a;
            out[l.xMajor ? f.index(aa, static_cast<int>(b)) : f.index(static_cast<int>(b), aa)] =
                row[a];
          }
          n += static_cast<std::size_t>(aEnd - aBegin);
        }
        count += n;
      });
      finished += count.load();
      continue;
    }
    if (!l.xMajor && !result) result = scratch();
    executor.parallelFor(static_cast<std::size_t>(nb), [&](std::size_t b0, std::size_t b1) {
      std::vector<float> best(sna), row(sna);
      for (std::size_t b = b0; b < b1; ++b) {
        float* dst = l.xMajor && !l.flip ? out.data() + b * sna
                     : l.xMajor          ? row.data()
                                         : result.get() + b * sna;
        const auto [st, farField] = rowStencil(b);
        finishSweepRow(finishBuild, grid.get(), fromBelow.get(), fromAbove.get(), na, nb,
                       static_cast<int>(b), m, step, drop, *st, farField, 0, na, best,
                       std::span<float>(dst, sna));
        if (l.xMajor && l.flip)
          for (int a = 0; a < na; ++a) out[b * sna + (na - 1 - a)] = row[a];
      }
    });
    finished += texels;
    if (!l.xMajor) {
      // result is (a = row, b = col); transpose in blocks that stay in cache.
      constexpr int kBlock = 64;
      executor.parallelFor(
          static_cast<std::size_t>((h + kBlock - 1) / kBlock), [&](std::size_t i0, std::size_t i1) {
            for (std::size_t bi = i0; bi < i1; ++bi) {
              const int r0 = static_cast<int>(bi) * kBlock;
              const int r1 = std::min(h, r0 + kBlock);
              for (int c0 = 0; c0 < w; c0 += kBlock) {
                const int c1 = std::min(w, c0 + kBlock);
                for (int r = r0; r < r1; ++r) {
                  const int a = l.flip ? h - 1 - r : r;
                  for (int c = c0; c < c1; ++c)
                    out[f.index(c, r)] = result[static_cast<std::size_t>(c) * sna + a];
                }
              }
            }
          });
    }
  }
  return finished;
}

}  // namespace

void useSweepKernels(SweepKernels k) { chosenKernels = k; }

bool sweepKernelsAreAvx2() { return avx2(); }

bool sweepKernelsAreAvx512() { return avx512(); }

void sweepDirections(const Heightfield& f, std::span<const double> azimuths, double drop,
                     std::span<const std::span<float>> outputs, Executor& executor,
                     double maxDistance) {
  sweep(f, azimuths, drop, maxDistance, outputs, nullptr, executor);
}

std::size_t sweepDirectionsSeeing(const Heightfield& f, std::span<const double> azimuths,
                                  double drop, std::span<const std::span<float>> outputs,
                                  const SampleRect& dirty, Executor& executor) {
  if (dirty.empty()) return 0;
  return sweep(f, azimuths, drop, std::numeric_limits<double>::infinity(), outputs, &dirty,
               executor);
}

void markTexelsSeeing(const Heightfield& f, std::span<const double> azimuths,
                      const SampleRect& dirty, std::span<std::uint8_t> mask) {
  if (dirty.empty()) return;
  for (double azimuth : azimuths) {
    const Layout l = layoutFor(f, azimuth);
    const Affected affected = affectedBy(dirty, l, f.width(), f.height());
    for (int b = 0; b < l.nb; ++b) {
      const auto [aBegin, aEnd] = affected.columns(b, l.m);
      for (int a = aBegin; a < aEnd; ++a) {
        const int aa = l.flip ? l.na - 1 - a : a;
        mask[l.xMajor ? f.index(aa, b) : f.index(b, aa)] = 1;
      }
    }
  }
}

void sweepDirection(const Heightfield& f, double azimuth, double drop, std::span<float> out,
                    Executor& executor) {
  const std::span<float> outputs[1] = {out};
  sweepDirections(f, std::span<const double>(&azimuth, 1), drop, outputs, executor);
}

}  // namespace terralux::detail
