// scan: march each ray one cell at a time, sampling every crossing of a column or row line
// (where the bilinear surface is exact and has its kinks), up to a short distance, and its end.
#include <cmath>

#include "engine/horizon_methods.h"

namespace terralux::detail {

void scanDirection(const Heightfield& f, double azimuth, double max_distance, double drop,
                   std::span<float> out, Executor& executor) {
  double vx, vy;
  gridDirection(f, azimuth, vx, vy);
  const double major = std::max(std::fabs(vx), std::fabs(vy));
  const double sx = vx / major, sy = vy / major;  // grid units per step, one of them +-1
  const double metres = 1.0 / major;              // metres per step
  const bool xMajor = std::fabs(vx) >= std::fabs(vy);
  const double minor = xMajor ? sy : sx;          // minor grid units per step
  const int w = f.width();
  executor.parallelFor(static_cast<std::size_t>(f.height()), [&](std::size_t r0, std::size_t r1) {
    for (std::size_t rr = r0; rr < r1; ++rr) {
      const int row = static_cast<int>(rr);
      for (int col = 0; col < w; ++col) {
        const double edge = distanceToEdge(col, row, sx, sy, w, f.height());
        const double reach = std::min(edge, max_distance / metres);  // in steps
        const long steps = static_cast<long>(std::floor(reach + 1e-9));
        const double z0 = f.at(col, row);
        double best = -std::numeric_limits<double>::infinity();
        // A sample at t steps. (The parabola of a cell between two samples is not looked
        // into: scan is the cheap method, and its top would cost a third bilinear look-up a
        // step; the reference and the sweep's near field do.)
        auto visit = [&](double t) {
          const double z = bilinear(f, std::clamp(col + sx * t, 0.0, w - 1.0),
                                    std::clamp(row + sy * t, 0.0, f.height() - 1.0));
          const double d = metres * t;
          best = std::max(best, (z - z0 - drop * d * d) / d);
        };
        // From t0 to t1 steps: the crossing of a minor grid line strictly inside, where the
        // surface has a kink, then the sample at t1.
        auto stepTo = [&](double t0, double t1) {
          const double minorPrev = xMajor ? row + sy * t0 : col + sx * t0;
          const double minorHere = xMajor ? row + sy * t1 : col + sx * t1;
          const double crossing = minor > 0 ? std::floor(minorHere) : std::ceil(minorHere);
          const double u = minor != 0 ? (crossing - minorPrev) / (minorHere - minorPrev) : 0;
          if (u > 1e-6 && u < 1 - 1e-6) visit(t0 + u * (t1 - t0));
          visit(t1);
        };
        for (long j = 1; j <= steps; ++j)
          stepTo(static_cast<double>(j - 1), static_cast<double>(j));
        // The rest of the way to the radius, to its end.
        if (reach - steps > 1e-6 && steps >= 1) stepTo(static_cast<double>(steps), reach);
        out[f.index(col, row)] = static_cast<float>(std::atan(best));
      }
    }
  });
}

}  // namespace terralux::detail
