// Internal: how the sweep lays a direction onto the grid (horizon_sweep.cpp), and which lines
// and texels an edit of a few samples reaches in that layout.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

#include "engine/heightfield.h"
#include "engine/horizon_methods.h"

namespace terralux::detail {

// How a direction maps onto the grid: a the major axis (one sample per step, running with
// the view), b the minor axis.
struct Layout {
  bool xMajor, flip;
  int na, nb;
  double m, step;  // minor cells and metres per major step
};

// The layout of the direction of grid azimuth `azimuth` on f.
Layout layoutFor(const Heightfield& f, double azimuth);

// Where a direction's work lies when only the texels that can see a rectangle of changed
// samples are wanted: the lines that pass within reach of it, and per row b the columns
// [aBegin, aEnd) whose texels are written by those lines alone.
struct Affected {
  long kLo = 0, kHi = -1;    // lines walked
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

// Where `dirty`, grown by the reach of the bilinear taps, puts the work in layout l.
Affected affectedBy(const SampleRect& dirty, const Layout& l, int width, int height);

}  // namespace terralux::detail
