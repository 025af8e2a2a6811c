// The whole-grid walk of four neighbouring lines at once, one line per lane of an AVX2
// vector of doubles (horizon_sweep.cpp walks one line at a time where the CPU lacks AVX2 or
// fewer than four lines are left); the lanes give the scalar walk's bits (sweep_lanes.h).
//
// What makes four lanes cheap: the lines meet each column at the same fraction and their
// rows are consecutive, so with the grid stored by columns (ColumnGrid) a lane's sample,
// crossing and gradient are one unaligned load for all four. Each lane keeps its own hull in
// a stack interleaved by lane, its top three points held in registers, so a push or a query
// that moves one point waits on no memory; the loops that pop or walk run until every lane
// is done, and the rare long tangent walk (a valley looking at a far ridge) finishes in the
// scalar search for that lane alone.
#include "engine/sweep_lanes.h"

namespace terralux::detail {

void ColumnGrid::fill(const float* grid, int na_, int nb_, Executor& executor) {
  na = na_, nb = nb_;
  ld = static_cast<std::size_t>(nb) + 2 * kPad;
  const std::size_t need = static_cast<std::size_t>(na) * ld;
  if (need > capacity) {
    data = makeBigArray<float>(need);
    capacity = need;
  }
  const std::size_t sna = static_cast<std::size_t>(na);
  // Blocks of columns: each reads a band of the row-major grid that stays in cache.
  constexpr int kBlock = 64;
  executor.parallelFor(
      static_cast<std::size_t>((na + kBlock - 1) / kBlock), [&](std::size_t i0, std::size_t i1) {
        for (std::size_t bi = i0; bi < i1; ++bi) {
          const int a0 = static_cast<int>(bi) * kBlock, a1 = std::min(na, a0 + kBlock);
          for (int b = -kPad; b < nb + kPad; ++b) {
            const float* row = grid + static_cast<std::size_t>(std::clamp(b, 0, nb - 1)) * sna;
            for (int a = a0; a < a1; ++a) column(a)[b] = row[a];
          }
        }
      });
}

#if TERRALUX_SWEEP_AVX2
[[gnu::target("avx2")]] void walkFourLines(const ColumnGrid& byColumn, int na, int nb, double m,
                                           const ColumnTable& col, int nearSteps, long k0,
                                           float* fromBelow, float* fromAbove) {
  using namespace lanes;
  int aLo, aHi;
  if (!lineColumns(na, nb, m, k0, k0 + 3, aLo, aHi)) return;
  const std::size_t sna = static_cast<std::size_t>(na);
  // A thread's hull stacks, kept across calls: a sample and a crossing per column and lane.
  thread_local std::vector<double> stackS, stackZ;
  const std::size_t capacity = 4 * (2 * sna + 2);
  if (stackS.size() < capacity) stackS.resize(capacity), stackZ.resize(capacity);
  LaneHulls hulls(stackS.data(), stackZ.data());
  constexpr int kHeld = 32;  // columns of points held back (more than nearSteps)
  static_assert(kHeld > kSweepNearSteps && (kHeld & (kHeld - 1)) == 0);
  LanePending ring[kHeld];
  for (auto& p : ring) p.sample = p.crossing = _mm256_setzero_pd();
  for (int a = aHi; a >= aLo; --a) {
    // The hulls hold the points nearSteps or more columns ahead, no nearer.
    if (a + nearSteps <= aHi) {
      const int ahead = a + nearSteps;
      const LanePending& far = ring[ahead & (kHeld - 1)];
      if (any(far.crossing)) hulls.push(col.sc[ahead], far.zCrossing, far.crossing);
      if (any(far.sample)) hulls.push(col.s[ahead], far.zSample, far.sample);
    }
    const float* column = byColumn.column(a);
    const LaneSample p = sampleLanes(column, col, nb, k0, a);
    const __m256d seeing = _mm256_and_pd(p.valid, hulls.nonEmpty());
    if (any(seeing)) {
      __m256d sC, zC, slope, inv;
      hulls.tangent(col.s[a], p.z, seeing, sC, zC);
      slopeTo(col.s[a], p.z, sC, zC, slope, inv);
      storeLaneSlopes(column, fromBelow, fromAbove, sna, nb, a, p, slope, inv, seeing);
    }
    ring[a & (kHeld - 1)] = pointsOf(p, byColumn, col, nb, k0, a);
  }
}

#endif  // TERRALUX_SWEEP_AVX2

}  // namespace terralux::detail
