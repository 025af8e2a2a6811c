// Internal, AVX2 only: what the four-lane walks share (sweep_walk_lanes.cpp over the whole
// grid, sweep_radius_lanes.cpp within a radius). Each lane does what the scalar walk does to
// its line, operation for operation and in the same order (no FMA, doubles throughout), so
// the lanes give the scalar walk's bits; only the control flow is shared.
#pragma once

#include <cstdint>

#include "engine/sweep_lines.h"

#if TERRALUX_SWEEP_AVX2
#include <immintrin.h>

namespace terralux::detail::lanes {

#define TERRALUX_LANES [[gnu::target("avx2"), gnu::always_inline]] inline

TERRALUX_LANES bool any(__m256d mask) { return _mm256_movemask_pd(mask) != 0; }
TERRALUX_LANES __m256d allLanes() { return _mm256_castsi256_pd(_mm256_set1_epi64x(-1)); }
TERRALUX_LANES __m256d asMask(__m256i m) { return _mm256_castsi256_pd(m); }
// Lanes of a 64-bit integer vector: x > y, x == y.
TERRALUX_LANES __m256d greater(__m256i x, __m256i y) { return asMask(_mm256_cmpgt_epi64(x, y)); }
TERRALUX_LANES __m256d equal(__m256i x, __m256i y) { return asMask(_mm256_cmpeq_epi64(x, y)); }
TERRALUX_LANES __m256i wide(long v) { return _mm256_set1_epi64x(v); }
TERRALUX_LANES __m256d load4(const float* p) { return _mm256_cvtps_pd(_mm_loadu_ps(p)); }
// The hull stack's index of point i of each lane (interleaved: point i of lane j at 4 i + j).
TERRALUX_LANES __m256i slots(__m256i i) {
  return _mm256_add_epi64(_mm256_slli_epi64(i, 2), _mm256_setr_epi64x(0, 1, 2, 3));
}
// (zN - zq)(sC - sq) >= (zC - zq)(sN - sq): from q, point N is seen at least as high as C.
TERRALUX_LANES __m256d seenHigher(__m256d sN, __m256d zN, __m256d sC, __m256d zC, __m256d sq,
                                  __m256d zq) {
  const __m256d lhs = _mm256_mul_pd(_mm256_sub_pd(zN, zq), _mm256_sub_pd(sC, sq));
  const __m256d rhs = _mm256_mul_pd(_mm256_sub_pd(zC, zq), _mm256_sub_pd(sN, sq));
  return _mm256_cmp_pd(lhs, rhs, _CMP_GE_OQ);
}
// storeTexelSlopes' minmod: the smaller where the two agree in sign, else 0.
TERRALUX_LANES __m256d limited(__m256d toLine, __m256d away) {
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d smaller = _mm256_blendv_pd(
      away, toLine,
      _mm256_cmp_pd(_mm256_andnot_pd(sign, toLine), _mm256_andnot_pd(sign, away), _CMP_LT_OQ));
  return _mm256_and_pd(smaller,
                       _mm256_cmp_pd(_mm256_mul_pd(toLine, away), _mm256_setzero_pd(), _CMP_GT_OQ));
}

// The lanes of `walking`, which tangentStep's linear steps left unfinished, finish alone:
// pointOf(j, zq of lane j) is lane j's tangent point, whose s and z go into (sC, zC).
template <class PointOf>
TERRALUX_LANES void finishAlone(__m256d walking, __m256d zq, const double* s, const double* z,
                                __m256d& sC, __m256d& zC, PointOf&& pointOf) {
  alignas(32) double zqs[4], sCs[4], zCs[4];
  _mm256_store_pd(zqs, zq);
  _mm256_store_pd(sCs, sC);
  _mm256_store_pd(zCs, zC);
  const int bits = _mm256_movemask_pd(walking);
  for (int j = 0; j < 4; ++j) {
    if (!(bits >> j & 1)) continue;
    const std::size_t at = 4 * static_cast<std::size_t>(pointOf(j, zqs[j])) + j;
    sCs[j] = s[at];
    zCs[j] = z[at];
  }
  sC = _mm256_load_pd(sCs);
  zC = _mm256_load_pd(zCs);
}

// Four upper convex hulls, one per lane, as SweepHull keeps one. The top three points of
// each are held in registers as well as in memory: a pop or a tangent step takes the next
// point from a register and reads the one after it, which is not needed until the step
// after, so most pushes and queries never wait on a load.
struct LaneHulls {
  double* s;  // point i of lane j at 4 i + j
  double* z;
  __m256i top;  // per lane, as SweepHull::top_
  // Points top, top - 1 and top - 2, where they exist.
  __m256d s0, z0, s1, z1, s2, z2;

  TERRALUX_LANES LaneHulls(double* s_, double* z_) : s(s_), z(z_) {
    clear();
    s0 = z0 = s1 = z1 = s2 = z2 = _mm256_setzero_pd();
  }
  TERRALUX_LANES void clear() { top = wide(-1); }
  TERRALUX_LANES __m256d nonEmpty() const { return greater(top, wide(-1)); }

  // Points i of the lanes in `mask` that have one (i >= 0) into (sv, zv).
  TERRALUX_LANES void read(__m256i i, __m256d mask, __m256d& sv, __m256d& zv) const {
    const __m256d has = _mm256_and_pd(mask, greater(i, wide(-1)));
    const __m256i at = slots(i);
    sv = _mm256_mask_i64gather_pd(sv, s, at, has, 8);
    zv = _mm256_mask_i64gather_pd(zv, z, at, has, 8);
  }

  // SweepHull::push(s, z) in the lanes of `mask`.
  TERRALUX_LANES void push(double sNew, __m256d zNew, __m256d mask) {
    const __m256d sv = _mm256_set1_pd(sNew);
    for (__m256d popping = mask;;) {
      popping = _mm256_and_pd(popping, greater(top, wide(0)));
      if (!any(popping)) break;
      const __m256d lhs = _mm256_mul_pd(_mm256_sub_pd(z1, zNew), _mm256_sub_pd(s0, sv));
      const __m256d rhs = _mm256_mul_pd(_mm256_sub_pd(z0, zNew), _mm256_sub_pd(s1, sv));
      popping = _mm256_and_pd(popping, _mm256_cmp_pd(lhs, rhs, _CMP_GE_OQ));
      if (!any(popping)) break;
      top = _mm256_add_epi64(top, _mm256_castpd_si256(popping));  // -1 where popped
      s0 = _mm256_blendv_pd(s0, s1, popping), z0 = _mm256_blendv_pd(z0, z1, popping);
      s1 = _mm256_blendv_pd(s1, s2, popping), z1 = _mm256_blendv_pd(z1, z2, popping);
      read(_mm256_sub_epi64(top, wide(2)), popping, s2, z2);
    }
    top = _mm256_sub_epi64(top, _mm256_castpd_si256(mask));
    s2 = _mm256_blendv_pd(s2, s1, mask), z2 = _mm256_blendv_pd(z2, z1, mask);
    s1 = _mm256_blendv_pd(s1, s0, mask), z1 = _mm256_blendv_pd(z1, z0, mask);
    s0 = _mm256_blendv_pd(s0, sv, mask), z0 = _mm256_blendv_pd(z0, zNew, mask);
    // The stack in memory: four scalar stores (AVX2 has no scatter).
    alignas(32) std::int64_t at[4];
    alignas(32) double zs[4];
    _mm256_store_si256(reinterpret_cast<__m256i*>(at), slots(top));
    _mm256_store_pd(zs, zNew);
    const int bits = _mm256_movemask_pd(mask);
    for (int j = 0; j < 4; ++j)
      if (bits >> j & 1) s[at[j]] = sNew, z[at[j]] = zs[j];
  }

  // SweepHull::bestSlope from (sq, zq) in the lanes of `mask` (whose hulls are not empty):
  // the tangent point's s and z. tangentStep's linear steps run in all lanes together; a
  // lane that would gallop on takes tangentStep itself, so the answer is the same.
  TERRALUX_LANES void tangent(double sqScalar, __m256d zq, __m256d mask, __m256d& sC,
                              __m256d& zC) const {
    const __m256d sq = _mm256_set1_pd(sqScalar);
    sC = s0, zC = z0;
    __m256d sN = s1, zN = z1, sNN = s2, zNN = z2;
    __m256i k = top;  // the current point's index
    __m256d walking = mask;
    constexpr int kLinearSteps = 4;  // as tangentStep's
    for (int n = 0; n <= kLinearSteps; ++n) {
      walking = _mm256_and_pd(walking, greater(k, wide(0)));
      if (!any(walking)) return;
      walking = _mm256_and_pd(walking, seenHigher(sN, zN, sC, zC, sq, zq));
      if (!any(walking)) return;
      if (n == kLinearSteps) break;  // these lanes gallop on, below
      k = _mm256_add_epi64(k, _mm256_castpd_si256(walking));
      sC = _mm256_blendv_pd(sC, sN, walking), zC = _mm256_blendv_pd(zC, zN, walking);
      sN = _mm256_blendv_pd(sN, sNN, walking), zN = _mm256_blendv_pd(zN, zNN, walking);
      read(_mm256_sub_epi64(k, wide(2)), walking, sNN, zNN);
    }
    alignas(32) std::int64_t tops[4];
    _mm256_store_si256(reinterpret_cast<__m256i*>(tops), top);
    finishAlone(walking, zq, s, z, sC, zC, [&](int j, double zqj) {
      const int last = static_cast<int>(tops[j]);
      auto at = [j, last](int p) { return 4 * static_cast<std::size_t>(last - p) + j; };
      return last - tangentStep(last, [&](int p) {  // point p from the top, p + 1 below it
               return (z[at(p + 1)] - zqj) * (s[at(p)] - sqScalar) >=
                      (z[at(p)] - zqj) * (s[at(p + 1)] - sqScalar);
             });
    });
  }
};

// The tangent slope and 1 / its distance from (sq, zq) to the tangent point (sC, zC).
TERRALUX_LANES void slopeTo(double sq, __m256d zq, __m256d sC, __m256d zC, __m256d& slope,
                            __m256d& inv) {
  inv = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_sub_pd(sC, _mm256_set1_pd(sq)));
  slope = _mm256_mul_pd(_mm256_sub_pd(zC, zq), inv);
}

// A column's points of the four lines, held back until they join the hulls.
// (alignas: outside an AVX2 build GCC aligns __m256d to 16 only, and std::vector<LanePending>
// would allocate for that.)
struct alignas(32) LanePending {
  __m256d zSample, zCrossing;
  __m256d sample, crossing;  // masks: which lanes have the point
};

// lineSample in four lanes: lines k0 .. k0 + 3 at column a.
struct LaneSample {
  long base;       // lane 0's row below the line
  double t;        // the fraction beyond it, the same in every lane
  __m256i row;     // each lane's row
  __m256d valid;   // lineSample's result
  __m256d inside;  // onGrid: a point of the hull, not only a viewpoint
  __m256d z;       // where valid
};

TERRALUX_LANES LaneSample sampleLanes(const float* column, const ColumnTable& col, int nb, long k0,
                                      int a) {
  LaneSample p;
  p.base = k0 + col.whole[a];
  p.row = _mm256_add_epi64(wide(p.base), _mm256_setr_epi64x(0, 1, 2, 3));
  p.t = col.t[a];
  const bool between = p.t > 0;
  const __m256i lastRow = wide(nb - 1);
  // inside: 0 <= row < nb - 1, or row == nb - 1 with t == 0; outside the edge: t > 0 and
  // row == -1 or nb - 1.
  const __m256d inRange =
      _mm256_andnot_pd(_mm256_or_pd(greater(wide(0), p.row), greater(p.row, lastRow)), allLanes());
  const __m256d atLast = equal(p.row, lastRow), belowFirst = equal(p.row, wide(-1));
  p.inside = between ? _mm256_andnot_pd(atLast, inRange) : inRange;
  const __m256d outsideEdge = between ? _mm256_or_pd(belowFirst, atLast) : _mm256_setzero_pd();
  p.valid = _mm256_or_pd(p.inside, outsideEdge);
  p.z = _mm256_setzero_pd();
  if (!any(p.valid)) return p;
  const float* at = column + p.base;  // lane 0's row
  const __m256d g0 = load4(at);
  __m256d z = g0;
  if (between) {
    z = _mm256_add_pd(z, _mm256_mul_pd(_mm256_set1_pd(p.t), _mm256_sub_pd(load4(at + 1), z)));
    // The padding makes the blend the edge row's height already, but for a zero's sign.
    z = _mm256_blendv_pd(z, g0, outsideEdge);
  }
  p.z = _mm256_sub_pd(z, _mm256_set1_pd(col.dropS[a]));
  return p;
}

// storeTexelSlopes in four lanes, for the lanes of `mask`: each line's slope, to a point
// 1 / inv away, for the texel at or above it and the one below.
TERRALUX_LANES void storeLaneSlopes(const float* column, float* fromBelow, float* fromAbove,
                                    std::size_t sna, int nb, int a, const LaneSample& p,
                                    __m256d slope, __m256d inv, __m256d mask) {
  const __m256i lastRow = wide(nb - 1);
  const int up = p.t > 0 ? 1 : 0;
  const __m256i above = _mm256_add_epi64(p.row, wide(up));
  // (double) row + t, as storeTexelSlopes' b0 + t; rows are small integers, exact.
  const double b0 = static_cast<double>(p.base);
  const __m256d rowD = _mm256_setr_pd(b0, b0 + 1, b0 + 2, b0 + 3);
  const __m256d lineRow = _mm256_add_pd(rowD, _mm256_set1_pd(p.t));
  const __m256d aboveD = _mm256_add_pd(rowD, _mm256_set1_pd(up));
  const float* h = column + p.base + up;  // lane 0's `above`
  const __m256d hAbove = load4(h), hBelow = load4(h - 1);
  const __m256d hUp = load4(h + 1), hDown = load4(h - 2);
  const __m256d hasDown = greater(above, wide(0));  // above >= 1
  const __m256d hasUp = greater(lastRow, above);    // above + 1 <= nb - 1
  const __m256d inGrid = _mm256_andnot_pd(greater(above, lastRow), allLanes());  // <= nb - 1
  alignas(32) double below[4], over[4];
  {  // fromBelow[above]: defined where above <= nb - 1
    const __m256d down = _mm256_and_pd(_mm256_sub_pd(hAbove, hBelow), hasDown);
    const __m256d upSlope = _mm256_blendv_pd(down, _mm256_sub_pd(hUp, hAbove), hasUp);
    const __m256d g = _mm256_blendv_pd(down, limited(down, upSlope), _mm256_and_pd(hasDown, hasUp));
    _mm256_store_pd(below,
                    _mm256_add_pd(slope, _mm256_mul_pd(_mm256_mul_pd(_mm256_sub_pd(aboveD, lineRow),
                                                                     _mm256_sub_pd(g, down)),
                                                       inv)));
  }
  {  // fromAbove[above - 1] = r: defined where above >= 1
    const __m256d upSlope = _mm256_and_pd(_mm256_sub_pd(hAbove, hBelow), inGrid);
    const __m256d rHasDown = greater(above, wide(1));  // r >= 1
    const __m256d downSlope = _mm256_blendv_pd(upSlope, _mm256_sub_pd(hBelow, hDown), rHasDown);
    const __m256d g = _mm256_blendv_pd(upSlope, limited(upSlope, downSlope), rHasDown);
    const __m256d rD = _mm256_sub_pd(aboveD, _mm256_set1_pd(1.0));
    _mm256_store_pd(over,
                    _mm256_sub_pd(slope, _mm256_mul_pd(_mm256_mul_pd(_mm256_sub_pd(lineRow, rD),
                                                                     _mm256_sub_pd(g, upSlope)),
                                                       inv)));
  }
  const int seen = _mm256_movemask_pd(mask);
  const int belowOk = seen & _mm256_movemask_pd(inGrid);
  const int overOk = seen & _mm256_movemask_pd(hasDown);
  const long aboveLane0 = p.base + up;
  for (int j = 0; j < 4; ++j) {
    const std::size_t r = static_cast<std::size_t>(aboveLane0 + j);
    if (belowOk >> j & 1) fromBelow[r * sna + a] = static_cast<float>(below[j]);
    if (overOk >> j & 1) fromAbove[(r - 1) * sna + a] = static_cast<float>(over[j]);
  }
}

// addCrossing in four lanes: the crossing's height and which lanes have one on the grid.
TERRALUX_LANES void crossingLanes(const ColumnGrid& byColumn, const ColumnTable& col, int nb,
                                  long k0, int a, __m256d& z, __m256d& onGrid) {
  z = onGrid = _mm256_setzero_pd();
  if (col.crossRow[a] == ColumnTable::kNoCrossing) return;
  const long first = k0 + col.crossRow[a];
  const __m256i crossing = _mm256_add_epi64(wide(first), _mm256_setr_epi64x(0, 1, 2, 3));
  onGrid = _mm256_andnot_pd(
      _mm256_or_pd(greater(wide(0), crossing), greater(crossing, wide(nb - 1))), allLanes());
  if (!any(onGrid)) return;
  const __m128 f0 = _mm_loadu_ps(byColumn.column(a) + first);
  const __m128 f1 = _mm_loadu_ps(byColumn.column(a + 1) + first);
  const __m256d rise = _mm256_cvtps_pd(_mm_sub_ps(f1, f0));  // float, as g[1] - g[0]
  z = _mm256_sub_pd(
      _mm256_add_pd(_mm256_cvtps_pd(f0), _mm256_mul_pd(_mm256_set1_pd(col.u[a]), rise)),
      _mm256_set1_pd(col.dropSc[a]));
}

// Column a's points of the four lines, as the scalar walks hold them: the sample where it is
// on the grid (outside it, a viewpoint only; sampleLanes' inside is within its valid), and the
// crossing.
TERRALUX_LANES LanePending pointsOf(const LaneSample& p, const ColumnGrid& byColumn,
                                    const ColumnTable& col, int nb, long k0, int a) {
  LanePending points;
  points.zSample = p.z;
  points.sample = p.inside;
  crossingLanes(byColumn, col, nb, k0, a, points.zCrossing, points.crossing);
  return points;
}

}  // namespace terralux::detail::lanes

#endif  // TERRALUX_SWEEP_AVX2
