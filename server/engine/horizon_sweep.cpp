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
#include <cmath>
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

}  // namespace

void sweepDirection(const Heightfield& f, double azimuth, double drop, std::span<float> out,
                    Executor& executor) {
  const int w = f.width(), h = f.height();
  const double vx = std::sin(azimuth) / f.dx(), vy = -std::cos(azimuth) / f.dy();
  const bool xMajor = std::fabs(vx) >= std::fabs(vy);
  // (a, b): a the major axis (one sample per step), b the minor axis.
  const int na = xMajor ? w : h, nb = xMajor ? h : w;
  const double ua = xMajor ? vx : vy, ub = xMajor ? vy : vx;
  const bool flip = ua < 0;  // index a runs against the view: mirror it
  const double m = ub / std::fabs(ua);   // minor cells per major step, |m| <= 1
  const double step = 1.0 / std::fabs(ua);  // metres per major step
  const std::size_t sna = static_cast<std::size_t>(na);
  auto sourceIndex = [&](int a, int b) {
    const int aa = flip ? na - 1 - a : a;
    return xMajor ? f.index(aa, b) : f.index(b, aa);
  };

  // Heights in (a, b) order, contiguous along a, with the view running towards +a.
  std::vector<float> grid(sna * nb);
  executor.parallelFor(static_cast<std::size_t>(nb), [&](std::size_t b0, std::size_t b1) {
    const auto heights = f.heights();
    for (std::size_t b = b0; b < b1; ++b)
      for (int a = 0; a < na; ++a) grid[b * sna + a] = heights[sourceIndex(a, static_cast<int>(b))];
  });

  // Slope seen by each texel from the line just below it (b - 1 < line <= b) and just above.
  std::vector<float> fromBelow(sna * nb, kNone), fromAbove(sna * nb, kNone);

  const double spanB = m * (na - 1);
  const long kFirst = static_cast<long>(std::floor(-std::max(0.0, spanB))) - 1;
  const long kLast = static_cast<long>(std::ceil(nb - std::min(0.0, spanB))) + 1;
  const std::size_t lines = static_cast<std::size_t>(kLast - kFirst + 1);

  // The points of a line at column a: its sample there and the minor crossing just beyond.
  struct ColumnPoints {
    int count = 0;
    double s[2], z[2];
  };
  executor.parallelFor(lines, [&](std::size_t l0, std::size_t l1) {
    Hull hull(2 * sna);  // column samples and minor crossings
    std::vector<ColumnPoints> pending(sna);
    for (std::size_t l = l0; l < l1; ++l) {
      const double k = static_cast<double>(kFirst + static_cast<long>(l));
      hull.clear();
      for (int a = na - 1; a >= 0; --a) {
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
        const bool inside = y >= 0.0 && y <= nb - 1.0;
        double z = 0;
        if (inside) {
          const int b0 = std::min(static_cast<int>(y), nb - 1);
          const double t = y - b0;
          z = grid[static_cast<std::size_t>(b0) * sna + col];
          if (b0 + 1 <= nb - 1 && t > 0)
            z += t * (grid[static_cast<std::size_t>(b0 + 1) * sna + col] - z);
          z -= drop * s * s;
          const float slope = hull.bestSlope(s, z);
          const int above = static_cast<int>(std::ceil(y));  // texel at or above the line
          if (above <= nb - 1) fromBelow[static_cast<std::size_t>(above) * sna + col] = slope;
          if (above - 1 >= 0) fromAbove[static_cast<std::size_t>(above - 1) * sna + col] = slope;
          here.s[here.count] = s;
          here.z[here.count++] = z;
        }
        // Where the line crosses a minor grid line between columns a and a + 1 the bilinear
        // surface has a kink: that point goes on the hull too, so ridges between samples count.
        if (a + 1 < na && m != 0) {
          const double yNext = y + m;
          const double crossing = m > 0 ? std::floor(yNext) : std::ceil(yNext);
          const double u = (crossing - y) / m;  // fraction of the step, in (0, 1)
          // Crossings within rounding of a column sample (diagonals: |m| = 1 - ulp) are
          // that sample; two nearly coincident points would make a meaningless slope.
          if (u > 1e-6 && u < 1 - 1e-6 && crossing >= 0 && crossing <= nb - 1) {
            const std::size_t r = static_cast<std::size_t>(crossing) * sna;
            const double sc = (a + u) * step;
            here.s[here.count] = sc;
            here.z[here.count++] =
                grid[r + col] + u * (grid[r + col + 1] - grid[r + col]) - drop * sc * sc;
          }
        }
      }
    }
  });

  // Per texel: the exact near field along its own ray, the blended far field, the curvature
  // transform undone, and the angle.
  executor.parallelFor(static_cast<std::size_t>(nb), [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      for (int a = 0; a < na; ++a) {
        const double fb = static_cast<double>(b) - m * a;
        const float delta = static_cast<float>(fb - std::floor(fb));  // distance to line below
        const std::size_t i = b * sna + a;
        const float lo = fromBelow[i], hi = fromAbove[i];
        float far;
        if (lo != kNone && hi != kNone)
          far = lo + delta * (hi - lo);
        else
          far = lo != kNone ? lo : hi;
        const double s0 = a * step;
        const double z0 = grid[i] - drop * s0 * s0;
        double best = far;
        const int steps = std::min(kNearSteps, na - 1 - a);
        double bPrev = static_cast<double>(b);
        for (int j = 1; j <= steps; ++j) {
          const double bj = static_cast<double>(b) + m * j;
          // The minor crossing inside step j, then the sample at column a + j.
          const double crossing = m > 0 ? std::floor(bj) : std::ceil(bj);
          const double u = m != 0 ? (crossing - bPrev) / m : 0;
          if (u > 1e-6 && u < 1 - 1e-6 && crossing >= 0 && crossing <= nb - 1) {
            const std::size_t r = static_cast<std::size_t>(crossing) * sna + (a + j - 1);
            const double sc = s0 + (j - 1 + u) * step;
            const double zc = grid[r] + u * (grid[r + 1] - grid[r]) - drop * sc * sc;
            best = std::max(best, (zc - z0) / (sc - s0));
          }
          if (bj < 0.0 || bj > nb - 1.0) break;  // the ray leaves the grid
          const int r0 = std::min(static_cast<int>(bj), nb - 1);
          const double t = bj - r0;
          const std::size_t ri = static_cast<std::size_t>(r0) * sna + (a + j);
          double zj = grid[ri];
          if (r0 + 1 <= nb - 1 && t > 0) zj += t * (grid[ri + sna] - zj);
          const double sj = s0 + j * step;
          best = std::max(best, (zj - drop * sj * sj - z0) / (sj - s0));
          bPrev = bj;
        }
        float slope = static_cast<float>(best);
        if (slope != kNone) slope += static_cast<float>(2.0 * drop * s0);
        out[sourceIndex(a, static_cast<int>(b))] = fastAtan(slope);
      }
    }
  });
}

}  // namespace terralux::detail
