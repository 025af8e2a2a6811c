// The radius-limited walk (sweep_radius.cpp) of four neighbouring lines at once, one line
// per lane of an AVX2 vector of doubles; the lanes give the scalar walk's bits
// (sweep_lanes.h). The window's near hull is LaneHulls, as in the whole-grid walk; its far
// hull is four SweepPrefixHulls interleaved by lane, so that the tangent search from the
// window's near end, which reads point k of every lane at once, reads contiguous memory.
#include "engine/sweep_lanes.h"

namespace terralux::detail {

#if TERRALUX_SWEEP_AVX2
// (In lanes, not at this namespace's scope: a unity build puts other files after this one.)
namespace lanes {
namespace {

// Four SweepPrefixHulls: point i of lane j at 4 i + j, undo record n of lane j at 4 n + j.
// Appends and undoes are per lane and scalar, as SweepPrefixHull's.
struct LanePrefixHulls {
  struct Undo {
    int top;
    double s, z;      // what the append overwrote
    double appended;  // the s it appended
  };
  double* s;
  double* z;
  Undo* undo;
  int top[4], n[4];

  void clear() {
    for (int j = 0; j < 4; ++j) top[j] = -1, n[j] = 0;
  }
  bool empty(int j) const { return n[j] == 0; }
  double lastS(int j) const { return undo[4 * (n[j] - 1) + j].appended; }

  void append(int j, double sNew, double zNew) {
    auto at = [j](int i) { return 4 * static_cast<std::size_t>(i) + j; };
    int t = top[j];
    while (t > 0 && (z[at(t)] - z[at(t - 1)]) * (sNew - s[at(t - 1)]) <=
                        (zNew - z[at(t - 1)]) * (s[at(t)] - s[at(t - 1)]))
      --t;
    ++t;
    undo[4 * n[j]++ + j] = {top[j], s[at(t)], z[at(t)], sNew};
    s[at(t)] = sNew;
    z[at(t)] = zNew;
    top[j] = t;
  }
  void undoLast(int j) {
    const Undo& u = undo[4 * --n[j] + j];
    s[4 * top[j] + j] = u.s;
    z[4 * top[j] + j] = u.z;
    top[j] = u.top;
  }

  TERRALUX_LANES __m256i tops() const {
    return _mm256_cvtepi32_epi64(_mm_loadu_si128(reinterpret_cast<const __m128i*>(top)));
  }
  TERRALUX_LANES __m256d nonEmpty() const { return greater(tops(), wide(-1)); }

  // SweepPrefixHull::bestSlope from (sq, zq) in the lanes of `mask` (whose hulls are not
  // empty): the tangent point's s and z. As LaneHulls::tangent, from the near end.
  TERRALUX_LANES void tangent(double sqScalar, __m256d zq, __m256d mask, __m256d& sC,
                              __m256d& zC) const {
    const __m256d sq = _mm256_set1_pd(sqScalar);
    const __m256i last = tops();
    sC = _mm256_loadu_pd(s), zC = _mm256_loadu_pd(z);
    __m256d sN = _mm256_loadu_pd(s + 4), zN = _mm256_loadu_pd(z + 4);
    __m256d walking = mask;
    constexpr int kLinearSteps = 4;  // as tangentStep's
    for (int k = 0; k <= kLinearSteps; ++k) {
      walking = _mm256_and_pd(walking, greater(last, wide(k)));  // point k + 1 exists
      if (!any(walking)) return;
      walking = _mm256_and_pd(walking, seenHigher(sN, zN, sC, zC, sq, zq));
      if (!any(walking)) return;
      if (k == kLinearSteps) break;  // these lanes gallop on, below
      sC = _mm256_blendv_pd(sC, sN, walking), zC = _mm256_blendv_pd(zC, zN, walking);
      // Point k + 2 (read beyond a lane's top too: the scratch holds it, and the lane stops
      // before it is used).
      sN = _mm256_blendv_pd(sN, _mm256_loadu_pd(s + 4 * (k + 2)), walking);
      zN = _mm256_blendv_pd(zN, _mm256_loadu_pd(z + 4 * (k + 2)), walking);
    }
    finishAlone(walking, zq, s, z, sC, zC, [&](int j, double zqj) {
      auto at = [j](int i) { return 4 * static_cast<std::size_t>(i) + j; };
      return tangentStep(top[j], [&](int k) {
        return (z[at(k + 1)] - zqj) * (s[at(k)] - sqScalar) >=
               (z[at(k)] - zqj) * (s[at(k + 1)] - sqScalar);
      });
    });
  }
};

// A thread's scratch, kept across calls.
struct LimitedLaneScratch {
  std::vector<double> nearS, nearZ, farS, farZ;
  std::vector<LanePrefixHulls::Undo> undo;
  std::vector<LanePending> points;  // per column
  void reserve(int na, int block) {
    // Points of a block (a sample and a crossing per column), and the far search's reads
    // past a lane's top.
    const std::size_t n = 4 * (2 * static_cast<std::size_t>(block) + 8);
    if (nearS.size() < n) nearS.resize(n), nearZ.resize(n), farS.resize(n), farZ.resize(n);
    if (undo.size() < n) undo.resize(n);
    if (points.size() < static_cast<std::size_t>(na)) points.resize(na);
  }
};

// Where the slope beats the best so far, it is the best (scalar consider()).
TERRALUX_LANES void considerLanes(__m256d slope, __m256d inv, __m256d mask, __m256d& best,
                                  __m256d& inverse) {
  const __m256d better = _mm256_and_pd(mask, _mm256_cmp_pd(slope, best, _CMP_GT_OQ));
  best = _mm256_blendv_pd(best, slope, better);
  inverse = _mm256_blendv_pd(inverse, inv, better);
}

}  // namespace
}  // namespace lanes

[[gnu::target("avx2")]] void walkFourLinesLimited(const ColumnGrid& byColumn, int na, int nb,
                                                  double m, const ColumnTable& col,
                                                  int nearSteps, long k0, double radius,
                                                  double radiusSteps, int block,
                                                  float* fromBelow, float* fromAbove) {
  using namespace lanes;
  int aLo, aHi;
  if (!lineColumns(na, nb, m, k0, k0 + 3, aLo, aHi)) return;
  const std::size_t sna = static_cast<std::size_t>(na);
  thread_local LimitedLaneScratch w;
  w.reserve(na, block);
  LaneHulls near(w.nearS.data(), w.nearZ.data());
  LanePrefixHulls far{w.farS.data(), w.farZ.data(), w.undo.data(), {}, {}};
  far.clear();
  LanePending* points = w.points.data();
  const double invRadius = 1 / radius;
  int pushedBlock = -1;
  for (int a = aHi; a >= aLo; --a) {
    const int first = a + nearSteps;
    if (block > 0 && first <= aHi) {
      const int q = first / block;
      if (q != pushedBlock) {
        pushedBlock = q;
        near.clear();
        far.clear();
        for (int c = (q + 1) * block; c <= std::min(aHi, (q + 2) * block - 1); ++c) {
          const LanePending& p = points[c];
          alignas(32) double zs[4], zc[4];
          _mm256_store_pd(zs, p.zSample);
          _mm256_store_pd(zc, p.zCrossing);
          const int sample = _mm256_movemask_pd(p.sample);
          const int crossing = _mm256_movemask_pd(p.crossing);
          for (int j = 0; j < 4; ++j) {
            if (sample >> j & 1) far.append(j, col.s[c], zs[j]);
            if (crossing >> j & 1) far.append(j, col.sc[c], zc[j]);
          }
        }
      }
      const LanePending& p = points[first];
      if (any(p.crossing)) near.push(col.sc[first], p.zCrossing, p.crossing);
      if (any(p.sample)) near.push(col.s[first], p.zSample, p.sample);
    }
    const double limit = col.s[a] + radius;
    for (int j = 0; j < 4; ++j)
      while (!far.empty(j) && far.lastS(j) > limit) far.undoLast(j);
    const float* column = byColumn.column(a);
    const LaneSample p = sampleLanes(column, col, nb, k0, a);
    if (any(p.valid)) {
      const double s = col.s[a];
      __m256d best = _mm256_set1_pd(-std::numeric_limits<double>::infinity());
      __m256d inverse = _mm256_setzero_pd();
      // The window's cut between two vertices of the line (in column a + radiusSteps or the
      // next): the last vertex at or within the limit and the first beyond it, per lane.
      const int cut = a + static_cast<int>(radiusSteps);
      if (cut + 1 <= aHi) {
        const LanePending& c0 = points[cut];
        const LanePending& c1 = points[cut + 1];
        // In increasing s, as each column lists them: sample, then crossing.
        const double vs[4] = {col.s[cut], col.sc[cut], col.s[cut + 1], col.sc[cut + 1]};
        const __m256d vz[4] = {c0.zSample, c0.zCrossing, c1.zSample, c1.zCrossing};
        const __m256d vm[4] = {c0.sample, c0.crossing, c1.sample, c1.crossing};
        __m256d hasLower = _mm256_setzero_pd(), hasUpper = hasLower;
        __m256d sLo = hasLower, zLo = hasLower, sUp = hasLower, zUp = hasLower;
        for (int v = 0; v < 4; ++v)
          if (vs[v] <= limit) {
            hasLower = _mm256_or_pd(hasLower, vm[v]);
            sLo = _mm256_blendv_pd(sLo, _mm256_set1_pd(vs[v]), vm[v]);
            zLo = _mm256_blendv_pd(zLo, vz[v], vm[v]);
          }
        for (int v = 3; v >= 0; --v)
          if (!(vs[v] <= limit)) {
            hasUpper = _mm256_or_pd(hasUpper, vm[v]);
            sUp = _mm256_blendv_pd(sUp, _mm256_set1_pd(vs[v]), vm[v]);
            zUp = _mm256_blendv_pd(zUp, vz[v], vm[v]);
          }
        const __m256d cand = _mm256_and_pd(p.valid, _mm256_and_pd(hasLower, hasUpper));
        if (any(cand)) {
          const __m256d zCut = _mm256_add_pd(
              zLo, _mm256_div_pd(_mm256_mul_pd(_mm256_sub_pd(zUp, zLo),
                                               _mm256_sub_pd(_mm256_set1_pd(limit), sLo)),
                                 _mm256_sub_pd(sUp, sLo)));
          const __m256d ir = _mm256_set1_pd(invRadius);  // limit - s = radius
          considerLanes(_mm256_mul_pd(_mm256_sub_pd(zCut, p.z), ir), ir, cand, best, inverse);
        }
      }
      if (block > 0) {
        __m256d sC, zC, slope, inv;
        const __m256d seeingNear = _mm256_and_pd(p.valid, near.nonEmpty());
        if (any(seeingNear)) {
          near.tangent(s, p.z, seeingNear, sC, zC);
          slopeTo(s, p.z, sC, zC, slope, inv);
          considerLanes(slope, inv, seeingNear, best, inverse);
        }
        const __m256d seeingFar = _mm256_and_pd(p.valid, far.nonEmpty());
        if (any(seeingFar)) {
          far.tangent(s, p.z, seeingFar, sC, zC);
          slopeTo(s, p.z, sC, zC, slope, inv);
          considerLanes(slope, inv, seeingFar, best, inverse);
        }
      }
      const __m256d store =
          _mm256_and_pd(p.valid, _mm256_cmp_pd(inverse, _mm256_setzero_pd(), _CMP_GT_OQ));
      if (any(store))
        storeLaneSlopes(column, fromBelow, fromAbove, sna, nb, a, p, best, inverse, store);
    }
    points[a] = pointsOf(p, byColumn, col, nb, k0, a);
  }
}

#endif  // TERRALUX_SWEEP_AVX2

}  // namespace terralux::detail
