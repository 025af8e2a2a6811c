// sweep: horizons along one azimuth for every sample in O(texels) (Timonen and Westerholm
// 2010; Barrett 2011).
//
// The grid is walked along parallel lines in the direction of view, one sample per crossing
// of a column or row line (where the bilinear surface is linear along the grid line, so the
// sample is exact, and where its kinks are). Walking a line from its far end, a stack keeps the upper convex hull of the samples
// seen so far; each sample is pushed and popped at most once. A texel lies between two lines
// one cell apart: its far field (beyond kNearSteps) is the blend of what the two lines see
// from its column, by its distance to each (exact on planes); its near field, where half a
// cell sideways is a large change of azimuth, is marched exactly along its own ray.
//
// Curvature is exact: heights become h(s) - drop s^2, s increasing along the view; the best
// hull point is unchanged for the texel at s0 and the true slope is the transformed one plus
// 2 drop s0 (= s0 / R_eff).
#include <atomic>
#include <cmath>
#include <memory>
#include <vector>

#include "engine/horizon_methods.h"

namespace terralux::detail {

namespace {

constexpr float kNone = -std::numeric_limits<float>::infinity();
// Major-axis steps marched exactly per texel; the lines' hulls supply what lies beyond.
constexpr int kNearSteps = 6;

// Upper convex hull of (s, z) points, s decreasing as points are added.
class Hull {
 public:
  explicit Hull(std::size_t capacity) : s_(capacity), z_(capacity) {}
  void clear() { top_ = -1; }

  // Adds (s, z), s smaller than every point so far. Points below the chord from the new
  // point to a farther one can never be a horizon again, so they are popped for good.
  void push(double s, double z) {
    while (top_ > 0 &&
           (z_[top_ - 1] - z) * (s_[top_] - s) >= (z_[top_] - z) * (s_[top_ - 1] - s))
      --top_;
    ++top_;
    s_[top_] = s;
    z_[top_] = z;
  }

  // Largest slope from (sq, zq), sq smaller than every point, to any point (-inf if none).
  // The slope to successive hull points is unimodal: walk out from the nearest until it falls.
  float bestSlope(double sq, double zq) const {
    int i = top_;
    if (i < 0) return kNone;
    while (i > 0 && (z_[i - 1] - zq) * (s_[i] - sq) >= (z_[i] - zq) * (s_[i - 1] - sq)) --i;
    return static_cast<float>((z_[i] - zq) / (s_[i] - sq));
  }

 private:
  std::vector<double> s_, z_;
  int top_ = -1;
};


// The near field of a texel, as a stencil: for an integer row b the ray b + m j meets the
// same row offsets with the same weights at every column, so each sample is a fixed blend of
// two grid values at fixed offsets from the texel.
struct NearStencil {
  struct Tap {
    int da, db;        // offset of the first value (major, minor)
    int dbSecond;      // minor offset of the second value (same column, or next column)
    bool alongMajor;   // second value at (da + 1, db) instead of (da, db + 1)
    float w;           // weight of the second value
    float invDistance; // 1 / distance (metres)
    float drop;        // drop * distance: the curvature term of the slope
  };
  std::vector<Tap> taps;
  int reach = 0;             // largest major offset
  int minDb = 0, maxDb = 0;  // minor offsets touched
};

NearStencil nearStencil(double m, double step, double drop) {
  NearStencil st;
  for (int j = 1; j <= kNearSteps; ++j) {
    const double y0 = m * (j - 1), y1 = m * j;
    // The minor crossing strictly inside step j (a kink of the bilinear surface).
    const double crossing = m > 0 ? std::floor(y1) : std::ceil(y1);
    const double u = m != 0 ? (crossing - y0) / m : 0;
    if (u > 1e-6 && u < 1 - 1e-6) {
      const double d = (j - 1 + u) * step;
      st.taps.push_back({j - 1, static_cast<int>(crossing), static_cast<int>(crossing), true,
                         static_cast<float>(u), static_cast<float>(1 / d),
                         static_cast<float>(drop * d)});
    }
    double r = std::floor(y1);
    if (y1 - r > 1 - 1e-6) r += 1;  // within rounding of the next row: that row alone
    const double frac = y1 - r < 1e-6 ? 0.0 : y1 - r;
    const double d = j * step;
    st.taps.push_back({j, static_cast<int>(r), static_cast<int>(r) + (frac > 0 ? 1 : 0), false,
                       static_cast<float>(frac), static_cast<float>(1 / d),
                       static_cast<float>(drop * d)});
  }
  for (const auto& t : st.taps) {
    st.reach = std::max(st.reach, t.da + (t.alongMajor ? 1 : 0));
    st.minDb = std::min(st.minDb, t.db);
    st.maxDb = std::max({st.maxDb, t.db, t.dbSecond});
  }
  return st;
}

// One row b of the (a, b) grid: best = max(near-field slope, far-field blend), as angles.
TERRALUX_AVX2_CLONES
void finishRow(const float* grid, const float* fromBelow, const float* fromAbove, int na,
               int nb, int b, double m, double step, double drop, const NearStencil& st,
               int aBegin, int aEnd, std::vector<float>& best, std::span<float> out) {
  const std::size_t sna = static_cast<std::size_t>(na);
  const float* row = grid + static_cast<std::size_t>(b) * sna;
  const float* below = fromBelow + static_cast<std::size_t>(b) * sna;
  const float* above = fromAbove + static_cast<std::size_t>(b) * sna;
  // Far field: the two lines blended by the texel's distance to the line below.
  for (int a = aBegin; a < aEnd; ++a) {
    const float fb = static_cast<float>(b - m * a);
    const float delta = fb - std::floor(fb);
    const float lo = below[a], hi = above[a];
    const float both = lo + delta * (hi - lo);
    float far = lo == kNone ? hi : hi == kNone ? lo : both;
    far = far == kNone ? kNone : far + static_cast<float>(2.0 * drop * step) * a;
    best[a] = far;
  }
  // Near field, fast where the whole stencil lies inside the grid.
  const bool rowsInside = b + st.minDb >= 0 && b + st.maxDb <= nb - 1;
  const int aFast = std::clamp(rowsInside ? na - st.reach : 0, aBegin, aEnd);
  for (const auto& t : st.taps) {
    const float* first = grid + static_cast<std::size_t>(b + t.db) * sna + t.da;
    const float* second =
        t.alongMajor ? first + 1 : grid + static_cast<std::size_t>(b + t.dbSecond) * sna + t.da;
    const float w = t.w, inv = t.invDistance, c = t.drop;
    for (int a = aBegin; a < aFast; ++a) {
      const float z = first[a] + w * (second[a] - first[a]);
      best[a] = std::max(best[a], (z - row[a]) * inv - c);
    }
  }
  // The rest (near the edges of the grid): march each ray, stopping where it leaves.
  for (int a = aFast; a < aEnd; ++a) {
    for (const auto& t : st.taps) {
      if (a + t.da + (t.alongMajor ? 1 : 0) > na - 1) break;
      const int r1 = b + t.db, r2 = b + t.dbSecond;
      if (r1 < 0 || r1 > nb - 1) break;
      const float v1 = grid[static_cast<std::size_t>(r1) * sna + a + t.da];
      float z = v1;
      if (t.w > 0) {
        if (!t.alongMajor && (r2 < 0 || r2 > nb - 1)) break;
        const float v2 = t.alongMajor ? grid[static_cast<std::size_t>(r1) * sna + a + t.da + 1]
                                      : grid[static_cast<std::size_t>(r2) * sna + a + t.da];
        z = v1 + t.w * (v2 - v1);
      }
      best[a] = std::max(best[a], (z - row[a]) * t.invDistance - t.drop);
    }
  }
  for (int a = aBegin; a < aEnd; ++a) out[a] = fastAtan(best[a]);
}


// The points of a line at column a: its sample there and the minor crossing just beyond.
struct ColumnPoints {
  int count = 0;
  double s[2], z[2];
};

// The lines of one direction, [kFirst, kLast]: fills fromBelow / fromAbove with the far-field
// slope each line sees from each column it crosses.
TERRALUX_AVX2_CLONES
void walkLines(const float* grid, int na, int nb, double m, double step, double drop, long kFirst,
               long kLast, float* fromBelow, float* fromAbove, Hull& hull,
               ColumnPoints* pending) {
  const std::size_t sna = static_cast<std::size_t>(na);
  const double invM = m != 0 ? 1.0 / m : 0.0;
  for (long line = kFirst; line <= kLast; ++line) {
    const double k = static_cast<double>(line);
    // Only the columns where the line is within a cell of the grid matter.
    int aLo = 0, aHi = na - 1;
    if (m != 0) {
      const double e0 = (-1.0 - k) * invM, e1 = (nb - k) * invM;
      aLo = std::max(0, static_cast<int>(std::floor(std::min(e0, e1))));
      aHi = std::min(na - 1, static_cast<int>(std::ceil(std::max(e0, e1))));
    } else if (k < -1 || k > nb) {
      continue;
    }
    if (aLo > aHi) continue;
    hull.clear();
    for (int a = aHi + 1; a <= std::min(na - 1, aHi + kNearSteps); ++a) pending[a].count = 0;
    for (int a = aHi; a >= aLo; --a) {
      // The hull holds the points kNearSteps or more columns ahead, no nearer.
      if (a + kNearSteps < na) {
        const ColumnPoints& p = pending[a + kNearSteps];
        for (int i = p.count - 1; i >= 0; --i) hull.push(p.s[i], p.z[i]);
      }
      ColumnPoints& here = pending[a];
      here.count = 0;
      const double y = k + m * a;
      const std::size_t col = static_cast<std::size_t>(a);
      const double s = a * step;
      // The row below the line and the fraction beyond it, from m a alone: lines one apart
      // then land exactly one row apart, so no two lines write the same texel (k + m a
      // rounds differently for different k, which made neighbouring lines race for a texel).
      const double ma = m * a, whole = std::floor(ma), t = ma - whole;  // t exact
      const long row = line + static_cast<long>(whole);
      if (row >= 0 && (row < nb - 1 || (row == nb - 1 && t == 0))) {
        const int b0 = static_cast<int>(row);
        const float* g = grid + static_cast<std::size_t>(b0) * sna + col;
        double z = g[0];
        if (t > 0) z += t * (g[sna] - z);  // t > 0 implies b0 + 1 <= nb - 1
        z -= drop * s * s;
        const float slope = hull.bestSlope(s, z);
        const int above = b0 + (t > 0 ? 1 : 0);  // texel at or above the line
        if (above <= nb - 1) fromBelow[static_cast<std::size_t>(above) * sna + col] = slope;
        if (above >= 1) fromAbove[static_cast<std::size_t>(above - 1) * sna + col] = slope;
        here.s[0] = s;
        here.z[0] = z;
        here.count = 1;
      }
      // Where the line crosses a minor grid line between columns a and a + 1 the bilinear
      // surface has a kink: that point goes on the hull too, so ridges between samples count.
      if (a + 1 < na && m != 0) {
        const double yNext = y + m;
        const double crossing = m > 0 ? std::floor(yNext) : std::ceil(yNext);
        const double u = (crossing - y) * invM;  // fraction of the step, in (0, 1)
        // Crossings within rounding of a column sample are that sample.
        if (u > 1e-6 && u < 1 - 1e-6 && crossing >= 0 && crossing <= nb - 1) {
          const float* g = grid + static_cast<std::size_t>(crossing) * sna + col;
          const double sc = (a + u) * step;
          here.s[here.count] = sc;
          here.z[here.count++] = g[0] + u * (g[1] - g[0]) - drop * sc * sc;
        }
      }
    }
  }
}

// How a direction maps onto the grid: a the major axis (one sample per step, running with
// the view), b the minor axis.
struct Layout {
  bool xMajor, flip;
  int na, nb;
  double m, step;  // minor cells and metres per major step
};

Layout layoutFor(const Heightfield& f, double azimuth) {
  double vx, vy;
  gridDirection(f, azimuth, vx, vy);
  Layout l;
  l.xMajor = std::fabs(vx) >= std::fabs(vy);
  l.na = l.xMajor ? f.width() : f.height();
  l.nb = l.xMajor ? f.height() : f.width();
  const double ua = l.xMajor ? vx : vy, ub = l.xMajor ? vy : vx;
  l.flip = ua < 0;
  l.m = ub / std::fabs(ua);
  // Axis and diagonal directions come out of sin/cos a few ulps off 0 and 1; snap them so
  // that no sample is split into a weight of 1e-16 and its complement.
  if (std::fabs(l.m) < 1e-9) l.m = 0;
  if (std::fabs(std::fabs(l.m) - 1) < 1e-9) l.m = l.m > 0 ? 1 : -1;
  l.step = 1.0 / std::fabs(ua);
  return l;
}

// Where a direction's work lies when only the texels that can see a rectangle of changed
// samples are wanted: the lines that pass within reach of it, and per row b the columns
// [aBegin, aEnd) whose texels are written by those lines alone.
struct Affected {
  long kLo = 0, kHi = -1;  // lines walked
  double cLo = 0, cHi = -1;  // texels with b - m a in [cLo, cHi] and a <= aMax are finished
  int aMax = -1;
  // The columns of row b to finish.
  std::pair<int, int> columns(int b, double m) const {
    if (m == 0) return b >= cLo && b <= cHi ? std::pair{0, aMax + 1} : std::pair{0, 0};
    // b - m a in [cLo, cHi]  <=>  a in [(b - cHi) / m, (b - cLo) / m] (swapped for m < 0).
    double lo = (b - cHi) / m, hi = (b - cLo) / m;
    if (lo > hi) std::swap(lo, hi);
    const int a0 = std::max(0, static_cast<int>(std::ceil(lo)));
    const int a1 = std::min(aMax, static_cast<int>(std::floor(hi)));
    return a0 <= a1 ? std::pair{a0, a1 + 1} : std::pair{0, 0};
  }
};

// `dirty` in the (a, b) frame of a layout, grown by `grow` samples and clipped.
Affected affectedBy(const SampleRect& dirty, const Layout& l, int width, int height) {
  constexpr int grow = 2;  // bilinear taps and the half-cell between a texel's two lines
  const int x0 = std::max(0, dirty.x0 - grow), x1 = std::min(width - 1, dirty.x1 - 1 + grow);
  const int y0 = std::max(0, dirty.y0 - grow), y1 = std::min(height - 1, dirty.y1 - 1 + grow);
  int a0, a1, b0, b1;
  if (l.xMajor) {
    a0 = l.flip ? width - 1 - x1 : x0;
    a1 = l.flip ? width - 1 - x0 : x1;
    b0 = y0;
    b1 = y1;
  } else {
    a0 = l.flip ? height - 1 - y1 : y0;
    a1 = l.flip ? height - 1 - y0 : y1;
    b0 = x0;
    b1 = x1;
  }
  // A line k runs through y = k + m a; those within [b0, b1] somewhere over [a0, a1].
  const double mLo = std::min(l.m * a0, l.m * a1), mHi = std::max(l.m * a0, l.m * a1);
  Affected out;
  // Texels whose own ray or either of their lines passes the grown rectangle (with a line of
  // slack each side: a texel lies up to one line away from the lines that write it).
  out.cLo = b0 - mHi - 3;
  out.cHi = b1 - mLo + 3;
  out.kLo = static_cast<long>(std::floor(out.cLo)) - 2;  // every line that writes them
  out.kHi = static_cast<long>(std::ceil(out.cHi)) + 2;
  out.aMax = a1;  // a texel sees only samples at larger a (and itself)
  return out;
}

// The sweep of every direction, or with `dirty` only the texels that can see those samples.
std::size_t sweep(const Heightfield& f, std::span<const double> azimuths, double drop,
                  std::span<const std::span<float>> outputs, const SampleRect* dirty,
                  Executor& executor) {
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
    if (kLast >= kFirst)
      executor.parallelFor(static_cast<std::size_t>(kLast - kFirst + 1),
                           [&](std::size_t l0, std::size_t l1) {
                             Hull hull(2 * sna);  // column samples and minor crossings
                             std::vector<ColumnPoints> pending(sna);
                             walkLines(grid.get(), na, nb, m, step, drop,
                                       kFirst + static_cast<long>(l0),
                                       kFirst + static_cast<long>(l1) - 1, fromBelow.get(),
                                       fromAbove.get(), hull, pending.data());
                           });

    // Per texel: near field, far field, angle; rows land in the output's own layout.
    const NearStencil stencil = nearStencil(m, step, drop);
    const std::span<float> out = outputs[d];
    if (dirty) {
      // Only the affected texels, written straight to their place in the output.
      std::atomic<std::size_t> count{0};
      executor.parallelFor(static_cast<std::size_t>(nb), [&](std::size_t b0, std::size_t b1) {
        std::vector<float> best(sna), row(sna);
        std::size_t n = 0;
        for (std::size_t b = b0; b < b1; ++b) {
          const auto [aBegin, aEnd] = affected.columns(static_cast<int>(b), m);
          if (aBegin >= aEnd) continue;
          finishRow(grid.get(), fromBelow.get(), fromAbove.get(), na, nb, static_cast<int>(b),
                    m, step, drop, stencil, aBegin, aEnd, best, row);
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
        finishRow(grid.get(), fromBelow.get(), fromAbove.get(), na, nb, static_cast<int>(b), m,
                  step, drop, stencil, 0, na, best, std::span<float>(dst, sna));
        if (l.xMajor && l.flip)
          for (int a = 0; a < na; ++a) out[b * sna + (na - 1 - a)] = row[a];
      }
    });
    finished += texels;
    if (!l.xMajor) {
      // result is (a = row, b = col); transpose in blocks that stay in cache.
      constexpr int kBlock = 64;
      executor.parallelFor(static_cast<std::size_t>((h + kBlock - 1) / kBlock),
                           [&](std::size_t i0, std::size_t i1) {
                             for (std::size_t bi = i0; bi < i1; ++bi) {
                               const int r0 = static_cast<int>(bi) * kBlock;
                               const int r1 = std::min(h, r0 + kBlock);
                               for (int c0 = 0; c0 < w; c0 += kBlock) {
                                 const int c1 = std::min(w, c0 + kBlock);
                                 for (int r = r0; r < r1; ++r) {
                                   const int a = l.flip ? h - 1 - r : r;
                                   for (int c = c0; c < c1; ++c)
                                     out[f.index(c, r)] =
                                         result[static_cast<std::size_t>(c) * sna + a];
                                 }
                               }
                             }
                           });
    }
  }
  return finished;
}

}  // namespace

void sweepDirections(const Heightfield& f, std::span<const double> azimuths, double drop,
                     std::span<const std::span<float>> outputs, Executor& executor) {
  sweep(f, azimuths, drop, outputs, nullptr, executor);
}

std::size_t sweepDirectionsSeeing(const Heightfield& f, std::span<const double> azimuths,
                                  double drop, std::span<const std::span<float>> outputs,
                                  const SampleRect& dirty, Executor& executor) {
  if (dirty.empty()) return 0;
  return sweep(f, azimuths, drop, outputs, &dirty, executor);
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
