// Internal: what the sweep's line walks share (horizon_sweep.cpp walks the lines over the
// whole grid, sweep_radius.cpp within a radius): where the lines meet each column, a line's
// sample and crossing there, and the far-field slopes it stores for the texels beside it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "engine/big_buffer.h"
#include "engine/executor.h"
#include "engine/sweep_hull.h"
#include "engine/sweep_near_field.h"

namespace terralux::detail {

// Where the lines of one direction meet column a, the same for every line: line k meets it
// at k + m a, so its row below is k + whole[a] with the fraction t[a] beyond (exact, from m a
// alone: lines one apart land exactly one row apart and never write the same texel), and it
// crosses the minor grid line k + crossRow[a] at the fraction u[a] of the step to a + 1
// (a kink of the bilinear surface). Computed once per direction, so the walk has no floor,
// no division and no test of the direction in it.
struct ColumnTable {
  static constexpr int kNoCrossing = std::numeric_limits<int>::min();
  std::vector<int> whole, crossRow;
  std::vector<double> t, s, u, sc, dropS, dropSc;

  ColumnTable(int na, double m, double step, double drop)
      : whole(na), crossRow(na), t(na), s(na), u(na), sc(na), dropS(na), dropSc(na) {
    const double invM = m != 0 ? 1.0 / m : 0.0;
    for (int a = 0; a < na; ++a) {
      const double ma = m * a, w = std::floor(ma);
      whole[a] = static_cast<int>(w);
      t[a] = ma - w;
      s[a] = a * step;
      dropS[a] = drop * s[a] * s[a];
      crossRow[a] = kNoCrossing;
      if (a + 1 < na && m != 0) {
        const double next = ma + m, crossing = m > 0 ? std::floor(next) : std::ceil(next);
        const double frac = (crossing - ma) * invM;  // in (0, 1)
        // Crossings within rounding of a column sample are that sample.
        if (frac > 1e-6 && frac < 1 - 1e-6) {
          crossRow[a] = static_cast<int>(crossing);
          u[a] = frac;
          sc[a] = (a + frac) * step;
          dropSc[a] = drop * sc[a] * sc[a];
        }
      }
    }
  }
};

// A column's points of a line, in increasing s: its sample and its crossing.
struct Pending {
  int count = 0;
  double s[2], z[2];
  void add(double s_, double z_) {
    s[count] = s_;
    z[count++] = z_;
  }
};

// The columns [aLo, aHi] where some line of [kLo, kHi] is within a cell of the grid (the
// only ones that matter); false if none.
inline bool lineColumns(int na, int nb, double m, long kLo, long kHi, int& aLo, int& aHi) {
  aLo = 0, aHi = na - 1;
  if (m != 0) {
    const double invM = 1.0 / m, lo = static_cast<double>(kLo), hi = static_cast<double>(kHi);
    const double e[4] = {(-1.0 - hi) * invM, (nb - lo) * invM, (-1.0 - lo) * invM,
                         (nb - hi) * invM};
    aLo = std::max(0, static_cast<int>(std::floor(std::min({e[0], e[1], e[2], e[3]}))));
    aHi = std::min(na - 1, static_cast<int>(std::ceil(std::max({e[0], e[1], e[2], e[3]}))));
  } else if (kHi < -1 || kLo > nb) {
    return false;
  }
  return aLo <= aHi;
}

// Line k's sample at column a, with curvature's drop (false where the line is off the grid):
// its height z and b0, the row below it. Within a cell outside the first or last row
// (onGrid false) the line takes that row's height: the texels of the edge row lie between
// such a line and one inside, and are blended from both as every other texel is. Such a
// sample is a viewpoint only, never a point of the hull: rays end at the grid's edge.
[[gnu::always_inline]] inline bool lineSample(const float* grid, std::size_t sna, int nb,
                                              const ColumnTable& col, long k, int a, double& z,
                                              int& b0, bool& onGrid) {
  const long row = k + col.whole[a];
  const double t = col.t[a];
  const bool inside = row >= 0 && (row < nb - 1 || (row == nb - 1 && t == 0));
  const bool outsideEdge = t > 0 && (row == -1 || row == nb - 1);
  if (!inside && !outsideEdge) return false;
  onGrid = inside;
  b0 = static_cast<int>(row);
  const float* column = grid + static_cast<std::size_t>(a);
  if (outsideEdge) {
    z = column[row < 0 ? 0 : static_cast<std::size_t>(nb - 1) * sna];
  } else {
    const float* g = column + static_cast<std::size_t>(b0) * sna;
    z = g[0];
    if (t > 0) z += t * (g[sna] - z);  // t > 0 implies b0 + 1 <= nb - 1
  }
  z -= col.dropS[a];
  return true;
}

// The far-field slopes for the texels either side of a line at column a. The line's own
// viewpoint (its height between the two texels, with curvature's drop) finds the tangent
// point on its hull; each texel's slope to it is taken from the texel's own height moved onto
// the line along its column's gradient instead. On a plane that is the line's height, as
// before; where the column bends (across a ridge or a gully) the line's interpolated height is
// not what the texel stands on, and blending two lines' slopes seen from there left an error
// of delta (1 - delta) times the column's second difference over the distance: most of the
// far field's tail on real DEMs (bench/horizon_tail).
// `slope` is the line's, to a point 1 / inv away.
[[gnu::always_inline]] inline void storeTexelSlopes(const float* grid, float* fromBelow,
                                                    float* fromAbove, std::size_t sna, int nb,
                                                    const ColumnTable& col, int a, int b0,
                                                    double slope, double inv) {
  const double t = col.t[a], line = b0 + t;
  const int above = b0 + (t > 0 ? 1 : 0);  // texel at or above the line
  const float* column = grid + a;
  auto h = [&](int r) { return static_cast<double>(column[static_cast<std::size_t>(r) * sna]); };
  // The gradient the viewpoint moves along: the smaller of the two one-sided ones where they
  // agree in sign, else none (minmod: a crest or a gully's texel stays at its own height, and
  // a cliff's edge does not throw it past either neighbour).
  auto limited = [](double toLine, double away) {  // selects, not branches: data decides
    const double smaller = std::fabs(toLine) < std::fabs(away) ? toLine : away;
    return toLine * away > 0 ? smaller : 0.0;
  };
  const std::size_t c = static_cast<std::size_t>(a);
  if (above <= nb - 1) {
    const double down = above >= 1 ? h(above) - h(above - 1) : 0.0;
    const double up = above + 1 <= nb - 1 ? h(above + 1) - h(above) : down;
    const double g = above >= 1 && above + 1 <= nb - 1 ? limited(down, up) : down;
    fromBelow[static_cast<std::size_t>(above) * sna + c] =
        static_cast<float>(slope + (above - line) * (g - down) * inv);
  }
  if (above >= 1) {
    const int r = above - 1;
    const double up = r + 1 <= nb - 1 ? h(r + 1) - h(r) : 0.0;  // a line past the last row
    const double down = r >= 1 ? h(r) - h(r - 1) : up;
    const double g = r >= 1 ? limited(up, down) : up;
    fromAbove[static_cast<std::size_t>(r) * sna + c] =
        static_cast<float>(slope - (line - r) * (g - up) * inv);
  }
}

// Where line k crosses a minor grid line between columns a and a + 1 the bilinear surface
// has a kink: that point goes on the hull too, so ridges between samples count. Adds it to p.
[[gnu::always_inline]] inline void addCrossing(const float* grid, std::size_t sna, int nb,
                                               const ColumnTable& col, long k, int a,
                                               Pending& p) {
  if (col.crossRow[a] == ColumnTable::kNoCrossing) return;
  const long crossing = k + col.crossRow[a];
  if (crossing < 0 || crossing > nb - 1) return;
  const float* g = grid + static_cast<std::size_t>(crossing) * sna + static_cast<std::size_t>(a);
  p.add(col.sc[a], g[0] + col.u[a] * (g[1] - g[0]) - col.dropSc[a]);
}

// A thread's scratch for a radius-limited walk, kept across calls.
struct LimitedScratch {
  SweepHull near{0};
  SweepPrefixHull far{0};
  std::vector<Pending> points;  // per column
  void reserve(int na, int block) {
    const std::size_t capacity = 2 * static_cast<std::size_t>(block) + 2;
    if (near.capacity() < capacity) near = SweepHull(capacity);
    if (far.capacity() < capacity) far = SweepPrefixHull(capacity);
    if (points.size() < static_cast<std::size_t>(na)) points.resize(na);
  }
};

// The radius-limited walk of line k (sweep_radius.cpp), compiled twice as the whole-grid walk
// is: portable, and for AVX2 (the same bits).
void walkLineLimitedPortable(const float* grid, int na, int nb, double m,
                             const ColumnTable& col, int nearSteps, long k, double radius,
                             double radiusSteps, int block, float* fromBelow, float* fromAbove,
                             LimitedScratch& w);
#if TERRALUX_SWEEP_AVX2
void walkLineLimitedWide(const float* grid, int na, int nb, double m, const ColumnTable& col,
                         int nearSteps, long k, double radius, double radiusSteps, int block,
                         float* fromBelow, float* fromAbove, LimitedScratch& w);
#else
inline constexpr auto walkLineLimitedWide = walkLineLimitedPortable;
#endif

// The (a, b) grid stored by columns, kPad rows of the edge rows' values either side: the
// rows four neighbouring lines meet at one column are then one unaligned load, for any lines
// within a few cells of the grid (walkFourLines).
struct ColumnGrid {
  static constexpr int kPad = 16;
  std::unique_ptr<float[], BigDeleter> data;
  std::size_t capacity = 0, ld = 0;
  int na = 0, nb = 0;
  void fill(const float* grid, int na, int nb, Executor& executor);
  // Row 0 of column a; rows -kPad to nb + kPad - 1 may be read.
  const float* column(int a) const { return data.get() + static_cast<std::size_t>(a) * ld + kPad; }
  float* column(int a) { return data.get() + static_cast<std::size_t>(a) * ld + kPad; }
};

// The whole-grid walk of lines [k0, k0 + 4) in the four lanes of an AVX2 vector
// (sweep_walk_lanes.cpp): the same bits as walking each alone.
#if TERRALUX_SWEEP_AVX2
void walkFourLines(const ColumnGrid& byColumn, int na, int nb, double m, const ColumnTable& col,
                   int nearSteps, long k0, float* fromBelow, float* fromAbove);
// The same for the radius-limited walk (sweep_radius_lanes.cpp).
void walkFourLinesLimited(const ColumnGrid& byColumn, int na, int nb, double m,
                          const ColumnTable& col, int nearSteps, long k0, double radius,
                          double radiusSteps, int block, float* fromBelow, float* fromAbove);
#endif

}  // namespace terralux::detail
