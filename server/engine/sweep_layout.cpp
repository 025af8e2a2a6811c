#include "engine/sweep_layout.h"

#include <algorithm>
#include <cmath>

namespace terralux::detail {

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

}  // namespace terralux::detail
