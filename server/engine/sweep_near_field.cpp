// The sweep's near field: each texel's own ray over its first kSweepNearSteps major steps,
// at every kink of the bilinear surface (taps) and at the top of each cell's parabola
// between them (segments), as fixed stencils vectorised along a row.
#include "engine/sweep_near_field.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/math.h"
#include "engine/sweep_hull.h"

// Before a loop whose written arrays alias none of what it reads: say so, or the alias
// checks for its many pointers stop it from vectorising.
#if defined(__clang__)
#if __has_feature(address_sanitizer)
#define TERRALUX_WRITES_ALIAS_NOTHING  // instrumented loops do not vectorise; asking warns
#else
#define TERRALUX_WRITES_ALIAS_NOTHING _Pragma("clang loop vectorize(assume_safety)")
#endif
#else
#define TERRALUX_WRITES_ALIAS_NOTHING _Pragma("GCC ivdep")
#endif

namespace terralux::detail {

namespace {

// The largest major offset and the minor offsets that a stencil's taps and tops touch.
void measureExtent(NearStencil& st) {
  st.reach = st.minDb = st.maxDb = 0;
  for (const auto& t : st.taps) {
    st.reach = std::max(st.reach, t.da + (t.alongMajor ? 1 : 0));
    st.minDb = std::min(st.minDb, t.db);
    st.maxDb = std::max({st.maxDb, t.db, t.dbSecond});
  }
  for (const auto& s : st.segments) {
    st.reach = std::max(st.reach, s.da + 1);
    st.minDb = std::min(st.minDb, s.db);
    st.maxDb = std::max(st.maxDb, s.db + 1);
  }
}

}  // namespace

// `steps` major steps of the ray, and only the taps within `reach` metres of the texel.
NearStencil nearStencil(double m, double step, double drop, int steps, double reach,
                        int peakSteps) {
  NearStencil st;
  for (int j = 1; j <= steps; ++j) {
    const double y0 = m * (j - 1), y1 = m * j;
    // The minor crossing strictly inside step j (a kink of the bilinear surface).
    const double crossing = m > 0 ? std::floor(y1) : std::ceil(y1);
    const double u = m != 0 ? (crossing - y0) / m : 0;
    if (u > 1e-6 && u < 1 - 1e-6 && (j - 1 + u) * step <= reach) {
      const double d = (j - 1 + u) * step;
      st.taps.push_back({j - 1, static_cast<int>(crossing), static_cast<int>(crossing), true,
                         static_cast<float>(u), static_cast<float>(1 / d),
                         static_cast<float>(drop * d), static_cast<float>(d)});
    }
    double r = std::floor(y1);
    if (y1 - r > 1 - 1e-6) r += 1;  // within rounding of the next row: that row alone
    const double frac = y1 - r < 1e-6 ? 0.0 : y1 - r;
    const double d = j * step;
    if (d > reach) break;
    st.taps.push_back({j, static_cast<int>(r), static_cast<int>(r) + (frac > 0 ? 1 : 0), false,
                       static_cast<float>(frac), static_cast<float>(1 / d),
                       static_cast<float>(drop * d), static_cast<float>(d)});
  }
  // Successive taps bound one cell each: the one around the ray's midpoint between them.
  for (std::size_t i = 1; i < st.taps.size(); ++i) {
    const NearStencil::Tap &p = st.taps[i - 1], &q = st.taps[i];
    if (q.distance > (peakSteps + 1e-6) * step) break;
    const double mid = 0.5 * (p.distance + q.distance) / step;  // major steps
    NearStencil::Segment s;
    s.from = static_cast<int>(i - 1);
    s.to = static_cast<int>(i);
    s.da = static_cast<int>(std::floor(mid));
    s.db = static_cast<int>(std::floor(m * mid));
    s.twistScale = static_cast<float>(m / (step * step));
    s.d1 = p.distance;
    s.d2 = q.distance;
    s.invLength = 1.0f / (q.distance - p.distance);
    st.segments.push_back(s);
  }
  if (!st.segments.empty() && st.segments.back().to >= NearStencil::kMaxTopTaps)
    throw std::logic_error("nearStencil: parabola tops past the taps kept for them");
  measureExtent(st);
  return st;
}

NearStencil cutAtEdge(const NearStencil& st, int b, int nb) {
  auto onGrid = [&](const NearStencil::Tap& t) {
    const int r2 = t.w > 0 && !t.alongMajor ? b + t.dbSecond : b + t.db;
    return b + t.db >= 0 && b + t.db <= nb - 1 && r2 >= 0 && r2 <= nb - 1;
  };
  std::size_t n = 0;
  while (n < st.taps.size() && onGrid(st.taps[n])) ++n;
  NearStencil cut;
  if (n == st.taps.size()) return cut;  // does not leave: no taps, the far field stays
  cut.taps.assign(st.taps.begin(), st.taps.begin() + static_cast<std::ptrdiff_t>(n));
  for (const auto& s : st.segments)
    if (static_cast<std::size_t>(s.to) < n && b + s.db >= 0 && b + s.db + 1 <= nb - 1)
      cut.segments.push_back(s);
  measureExtent(cut);
  return cut;
}

namespace {

// One row b of the (a, b) grid: best = max(near-field slope, far-field blend), as angles.
[[gnu::always_inline]] inline void finishRow(const float* grid, const float* fromBelow,
                                             const float* fromAbove, int na, int nb, int b,
                                             double m, double step, double drop,
                                             const NearStencil& st, bool farField, int aBegin,
                                             int aEnd, std::vector<float>& best,
                                             std::span<float> out) {
  const std::size_t sna = static_cast<std::size_t>(na);
  const float* row = grid + static_cast<std::size_t>(b) * sna;
  const float* below = fromBelow + static_cast<std::size_t>(b) * sna;
  const float* above = fromAbove + static_cast<std::size_t>(b) * sna;
  // Far field: the two lines blended by the texel's distance to the line below.
  if (!farField) std::fill(best.begin() + aBegin, best.begin() + aEnd, kNoHorizonSlope);
  for (int a = aBegin; farField && a < aEnd; ++a) {
    const float fb = static_cast<float>(b - m * a);
    const float delta = fb - std::floor(fb);
    const float lo = below[a], hi = above[a];
    const float both = lo + delta * (hi - lo);
    float far = lo == kNoHorizonSlope ? hi : hi == kNoHorizonSlope ? lo : both;
    far =
        far == kNoHorizonSlope ? kNoHorizonSlope : far + static_cast<float>(2.0 * drop * step) * a;
    best[a] = far;
  }
  // Tap t's height for the texel at column a; false where it is off the grid.
  auto tapValue = [&](const NearStencil::Tap& t, int a, float& z) {
    if (a + t.da + (t.alongMajor ? 1 : 0) > na - 1) return false;
    const int r1 = b + t.db, r2 = b + t.dbSecond;
    if (r1 < 0 || r1 > nb - 1) return false;
    const float v1 = grid[static_cast<std::size_t>(r1) * sna + a + t.da];
    z = v1;
    if (t.w > 0) {
      if (!t.alongMajor && (r2 < 0 || r2 > nb - 1)) return false;
      const float v2 = t.alongMajor ? grid[static_cast<std::size_t>(r1) * sna + a + t.da + 1]
                                    : grid[static_cast<std::size_t>(r2) * sna + a + t.da];
      z = v1 + t.w * (v2 - v1);
    }
    return true;
  };
  // Near field, fast where the whole stencil lies inside the grid.
  const bool rowsInside = b + st.minDb >= 0 && b + st.maxDb <= nb - 1;
  const int aFast = std::clamp(rowsInside ? na - st.reach : 0, aBegin, aEnd);
  // In chunks of columns: each tap's heights are kept for the parabola tops between taps,
  // which read them rather than interpolate them again.
  const float dropF = static_cast<float>(drop);
  constexpr int kChunk = 64;
  float tapZ[NearStencil::kMaxTopTaps][kChunk], unkept[kChunk];
  const std::size_t keptTaps = std::min<std::size_t>(st.taps.size(), NearStencil::kMaxTopTaps);
  for (int a0 = aBegin; a0 < aFast; a0 += kChunk) {
    const int n = std::min(kChunk, aFast - a0);
    float* bestChunk = best.data() + a0;
    const float* rowChunk = row + a0;
    for (std::size_t ti = 0; ti < st.taps.size(); ++ti) {
      const NearStencil::Tap& t = st.taps[ti];
      const float* first = grid + static_cast<std::size_t>(b + t.db) * sna + t.da + a0;
      const float* second = t.alongMajor
                                ? first + 1
                                : grid + static_cast<std::size_t>(b + t.dbSecond) * sna + t.da + a0;
      const float w = t.w, inv = t.invDistance, c = t.drop;
      float* z = ti < keptTaps ? tapZ[ti] : unkept;  // past the tops (the march to the edge)
      TERRALUX_WRITES_ALIAS_NOTHING
      for (int i = 0; i < n; ++i) {
        z[i] = first[i] + w * (second[i] - first[i]);
        bestChunk[i] = std::max(bestChunk[i], (z[i] - rowChunk[i]) * inv - c);
      }
    }
    for (const auto& s : st.segments) {
      const float* z1 = tapZ[s.from];
      const float* z2 = tapZ[s.to];
      const float* c0 = grid + static_cast<std::size_t>(b + s.db) * sna + s.da + a0;  // corners
      const float* c1 = c0 + sna;
      const float d1 = s.d1, d2 = s.d2, invLength = s.invLength, scale = s.twistScale;
      TERRALUX_WRITES_ALIAS_NOTHING
      for (int i = 0; i < n; ++i) {
        const float twist = (c1[i + 1] - c1[i]) - (c0[i + 1] - c0[i]);
        bestChunk[i] = std::max(bestChunk[i], parabolaPeakSlope(d1, z1[i], d2, z2[i], invLength,
                                                                twist * scale, rowChunk[i], dropF));
      }
    }
  }
  // The rest (near the edges of the grid): march each ray, stopping where it leaves. A ray
  // that leaves within the march has seen all it can: its lines, which may run on inside the
  // grid past where it left, are not its far field (the reference ends rays at the edge too;
  // blending a line that went on put a texel two rows from the edge at 25 degrees against
  // 4.3 on N46E008 at 40 directions).
  for (int a = aFast; a < aEnd; ++a) {
    int inside = 0;  // taps on the grid, the first ones
    float nearest = kNoHorizonSlope;
    for (const auto& t : st.taps) {
      float z;
      if (!tapValue(t, a, z)) break;
      nearest = std::max(nearest, (z - row[a]) * t.invDistance - t.drop);
      ++inside;
    }
    best[a] = inside < static_cast<int>(st.taps.size()) ? nearest : std::max(best[a], nearest);
    for (const auto& s : st.segments) {
      if (s.to >= inside || a + s.da + 1 > na - 1 || b + s.db < 0 || b + s.db + 1 > nb - 1) break;
      float z1 = 0, z2 = 0;  // both taps are inside (s.to < inside)
      tapValue(st.taps[s.from], a, z1);
      tapValue(st.taps[s.to], a, z2);
      const float* c0 = grid + static_cast<std::size_t>(b + s.db) * sna + a + s.da;
      const float twist = (c0[sna + 1] - c0[sna]) - (c0[1] - c0[0]);
      best[a] =
          std::max(best[a], parabolaPeakSlope(s.d1, z1, s.d2, z2, s.invLength, twist * s.twistScale,
                                              row[a], static_cast<float>(drop)));
    }
  }
  for (int a = aBegin; a < aEnd; ++a) out[a] = fastAtan(best[a]);
}

void finishRowPortable(const float* grid, const float* fromBelow, const float* fromAbove, int na,
                       int nb, int b, double m, double step, double drop, const NearStencil& st,
                       bool farField, int aBegin, int aEnd, std::vector<float>& best,
                       std::span<float> out) {
  finishRow(grid, fromBelow, fromAbove, na, nb, b, m, step, drop, st, farField, aBegin, aEnd, best,
            out);
}
#if TERRALUX_SWEEP_AVX2
[[gnu::target("avx2")]] void finishRowAvx2(const float* grid, const float* fromBelow,
                                           const float* fromAbove, int na, int nb, int b, double m,
                                           double step, double drop, const NearStencil& st,
                                           bool farField, int aBegin, int aEnd,
                                           std::vector<float>& best, std::span<float> out) {
  finishRow(grid, fromBelow, fromAbove, na, nb, b, m, step, drop, st, farField, aBegin, aEnd, best,
            out);
}
// Sixteen floats a vector: the whole sweep about 6 % faster on a Zen 4 EPYC (docs/
// accuracy-and-speed.md). clang takes no vector width in a target attribute.
#if defined(__clang__)
#define TERRALUX_AVX512_TARGET "avx2,avx512f,avx512vl,avx512bw,avx512dq"
#else
#define TERRALUX_AVX512_TARGET "avx2,avx512f,avx512vl,avx512bw,avx512dq,prefer-vector-width=512"
#endif
[[gnu::target(TERRALUX_AVX512_TARGET)]] void finishRowAvx512(
    const float* grid, const float* fromBelow, const float* fromAbove, int na, int nb, int b,
    double m, double step, double drop, const NearStencil& st, bool farField, int aBegin,
    int aEnd, std::vector<float>& best, std::span<float> out) {
  finishRow(grid, fromBelow, fromAbove, na, nb, b, m, step, drop, st, farField, aBegin, aEnd, best,
            out);
}
#undef TERRALUX_AVX512_TARGET
#else
constexpr auto finishRowAvx2 = finishRowPortable;
constexpr auto finishRowAvx512 = finishRowPortable;
#endif

}  // namespace

void finishSweepRow(FinishKernel kernel, const float* grid, const float* fromBelow,
                    const float* fromAbove, int na, int nb, int b, double m, double step,
                    double drop, const NearStencil& stencil, bool farField, int aBegin, int aEnd,
                    std::vector<float>& best, std::span<float> out) {
  const auto rowFinish = kernel == FinishKernel::kAvx512 ? finishRowAvx512
                         : kernel == FinishKernel::kAvx2 ? finishRowAvx2
                                                         : finishRowPortable;
  rowFinish(grid, fromBelow, fromAbove, na, nb, b, m, step, drop, stencil, farField, aBegin, aEnd,
            best, out);
}

}  // namespace terralux::detail
