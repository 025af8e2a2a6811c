// Analytic test scenes with closed-form answers (docs/design.md, "How we know it is right").
#pragma once

#include <cmath>
#include <vector>

#include "engine/heightfield.h"
#include "engine/horizon.h"
#include "engine/sky.h"

namespace terralux::test {

// Metric position of a sample: x east, y north.
inline double xOf(const Heightfield& f, int col) { return col * f.dx(); }
inline double yOf(const Heightfield& f, int row) { return -row * f.dy(); }

// z = f(x, y) sampled on a size x size grid of `cell` metres.
template <class F>
Heightfield sampled(int width, int height, double cell, F&& f) {
  Heightfield field(width, height, cell, cell);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      field.set(c, r, static_cast<float>(f(xOf(field, c), yOf(field, r))));
  return field;
}

// Infinite plane of slope b rising towards azimuth `upslope` (radians).
inline Heightfield plane(int size, double cell, double slope, double upslope) {
  return sampled(size, size, cell, [&](double x, double y) {
    return std::tan(slope) * (x * std::sin(upslope) + y * std::cos(upslope));
  });
}

// Earth curvature without dropCoefficient(): a long thin grid, `width` columns of `cell`
// metres, observed from its last (southern) row at height 0. Flat ground out to `nearD`
// metres north, then a cliff up to a slope that follows an earth of radius rEff at a constant
// elevation angle atan(tanA) as seen from the observer, out to `farD`: z = tanA d + d^2 /
// (2 rEff), so (z - d^2 / 2 rEff) / d = tanA for every d in [nearD, farD]; flat again beyond,
// for 5 km. The right drop lines the whole slope up at atan(tanA); too little drop shows its
// far end higher, too much its near edge lower.
inline Heightfield curvedEarthSlope(int width, double cell, double tanA, double nearD,
                                    double farD, double rEff) {
  const int rows = static_cast<int>(std::lround((farD + 5000) / cell)) + 1;
  return sampled(width, rows, cell, [&](double, double y) {
    const double d = y + (rows - 1) * cell;  // distance north of the last row
    return d >= nearD && d <= farD ? tanA * d + d * d / (2 * rEff) : 0.0;
  });
}

// The D horizon angles of one sample by a named method (reference: per-texel rays, so that
// large scenes stay cheap; others: the whole field).
inline std::vector<float> horizonsAt(const std::string& method, const Heightfield& f, int col,
                                     int row, const HorizonOptions& o) {
  std::vector<float> h(o.directions);
  if (method == "reference") {
    for (int k = 0; k < o.directions; ++k)
      h[k] = static_cast<float>(referenceHorizon(f, col, row, 2 * kPi * k / o.directions, o));
    return h;
  }
  InlineExecutor ex;
  const HorizonField field = makeHorizonMethod(method)->compute(f, o, ex);
  for (int k = 0; k < field.directions(); ++k) h[k] = field.at(k, col, row);
  return h;
}

// Effective horizons max(h, t, 0) of a sample with normal n.
inline std::vector<float> effectiveHorizons(const std::vector<float>& h, const Vec3& n) {
  std::vector<float> e(h.size());
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double az = 2 * kPi * k / h.size();
    const double t = std::atan(-(n.x * std::sin(az) + n.y * std::cos(az)) / n.z);
    e[k] = static_cast<float>(std::max({static_cast<double>(h[k]), t, 0.0}));
  }
  return e;
}

inline double svfAt(const std::string& method, const Heightfield& f, int col, int row,
                    const HorizonOptions& o) {
  const Vec3 n = computeNormals(f)[f.index(col, row)];
  const auto e = effectiveHorizons(horizonsAt(method, f, col, row, o), n);
  return skyViewFactor(n, e, 1, static_cast<int>(e.size()));
}

// The methods that must reproduce every closed form.
inline const std::vector<std::string>& exactMethods() {
  static const std::vector<std::string> m = {"reference", "sweep"};
  return m;
}

}  // namespace terralux::test
