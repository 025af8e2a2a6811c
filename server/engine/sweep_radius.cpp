// The sweep within a radius (--max-distance): each line's window of the points within the
// radius of a texel, kept as two exact hulls that together are the window's hull.
#include "engine/sweep_lines.h"

namespace terralux::detail {

namespace {

// As horizon_sweep.cpp's walk for one line, seeing only the points within `radius` metres
// along the line. With n = nearSteps (the near march's steps), the window of column a,
// columns a + n to a + radius / step, spans two blocks of `block` = floor(radius / step) - n
// columns: its near part is the suffix of the block of a + n (a hull pushed as the walk
// goes, emptied at each block), its far part a prefix of the next block (a hull of that block
// appended in increasing s, whose farthest points are undone as they leave the window). Both
// exact, so their best is.
[[gnu::always_inline]] inline void walkLineLimited(const float* grid, int na, int nb, double m,
                                                   const ColumnTable& col, int nearSteps,
                                                   long k, double radius, double radiusSteps,
                                                   int block, float* fromBelow,
                                                   float* fromAbove, LimitedScratch& w) {
  const std::size_t sna = static_cast<std::size_t>(na);
  int aLo, aHi;
  if (!lineColumns(na, nb, m, k, k, aLo, aHi)) return;
  w.near.clear();
  w.far.clear();
  const double invRadius = 1 / radius;
  int pushedBlock = -1;
  for (int a = aHi; a >= aLo; --a) {
    const int first = a + nearSteps;
    if (block > 0 && first <= aHi) {
      const int q = first / block;
      if (q != pushedBlock) {
        pushedBlock = q;
        w.near.clear();
        w.far.clear();
        for (int c = (q + 1) * block; c <= std::min(aHi, (q + 2) * block - 1); ++c)
          for (int i = 0; i < w.points[c].count; ++i)
            w.far.append(w.points[c].s[i], w.points[c].z[i]);
      }
      const Pending& p = w.points[first];
      for (int i = p.count - 1; i >= 0; --i) w.near.push(p.s[i], p.z[i]);
    }
    const double limit = col.s[a] + radius;
    while (!w.far.empty() && w.far.lastS() > limit) w.far.undo();
    Pending& here = w.points[a];
    here.count = 0;
    double z;
    int b0;
    bool onGrid;
    if (lineSample(grid, sna, nb, col, k, a, z, b0, onGrid)) {
      const double s = col.s[a];
      // The window ends between two vertices of the line (in column a + radiusSteps or the
      // next): the profile cut there, linear between them, is a candidate too.
      // The largest slope and 1 / its distance, of the cut and the two hulls' tangents.
      double best = -std::numeric_limits<double>::infinity(), inverse = 0;
      auto consider = [&](double slope, double inv) {
        if (slope > best) best = slope, inverse = inv;
      };
      const int cut = a + static_cast<int>(radiusSteps);
      if (cut + 1 <= aHi) {
        double vs[4], vz[4];
        int n = 0;
        for (int c = cut; c <= cut + 1; ++c)
          for (int i = 0; i < w.points[c].count; ++i, ++n) {
            vs[n] = w.points[c].s[i];
            vz[n] = w.points[c].z[i];
          }
        for (int i = 0; i + 1 < n; ++i)
          if (vs[i] <= limit && vs[i + 1] > limit) {
            const double zc = vz[i] + (vz[i + 1] - vz[i]) * (limit - vs[i]) / (vs[i + 1] - vs[i]);
            consider((zc - z) * invRadius, invRadius);  // limit - s = radius
          }
      }
      double slope, inv;
      if (block > 0 && w.near.bestSlope(s, z, slope, inv)) consider(slope, inv);
      if (block > 0 && w.far.bestSlope(s, z, slope, inv)) consider(slope, inv);
      if (inverse > 0) storeTexelSlopes(grid, fromBelow, fromAbove, sna, nb, col, a, b0, best, inverse);
      here.s[0] = s;
      here.z[0] = z;
      here.count = onGrid ? 1 : 0;
    }
    addCrossing(grid, sna, nb, col, k, a, here);
  }
}

}  // namespace

void walkLineLimitedPortable(const float* grid, int na, int nb, double m,
                             const ColumnTable& col, int nearSteps, long k, double radius,
                             double radiusSteps, int block, float* fromBelow, float* fromAbove,
                             LimitedScratch& w) {
  walkLineLimited(grid, na, nb, m, col, nearSteps, k, radius, radiusSteps, block, fromBelow,
                  fromAbove, w);
}
#if TERRALUX_SWEEP_AVX2
[[gnu::target("avx2")]] void walkLineLimitedWide(const float* grid, int na, int nb, double m,
                                                 const ColumnTable& col, int nearSteps, long k,
                                                 double radius, double radiusSteps, int block,
                                                 float* fromBelow, float* fromAbove,
                                                 LimitedScratch& w) {
  walkLineLimited(grid, na, nb, m, col, nearSteps, k, radius, radiusSteps, block, fromBelow,
                  fromAbove, w);
}
#endif

}  // namespace terralux::detail
