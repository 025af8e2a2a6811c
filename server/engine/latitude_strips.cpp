#include "engine/latitude_strips.h"

#include <algorithm>
#include <cmath>

#include "engine/blended_runs.h"

namespace terralux {

std::vector<int> latitudeKnots(std::span<const double> rowDx, std::span<const double> rowDy,
                               double tolerance) {
  if (rowDx.size() != rowDy.size() || rowDx.empty())
    throw InvalidInput("latitude knots: one dx and one dy per row are needed");
  if (!(tolerance > 0)) throw InvalidInput("latitude knots: tolerance must be > 0");
  for (std::size_t r = 0; r < rowDx.size(); ++r)
    if (!(std::isfinite(rowDx[r]) && rowDx[r] > 0 && std::isfinite(rowDy[r]) && rowDy[r] > 0))
      throw InvalidInput("latitude knots: row " + std::to_string(r) + " has no positive cell size");
  const double spread = (1 + tolerance) * (1 + tolerance);
  const int last = static_cast<int>(rowDx.size()) - 1;
  std::vector<int> knots = {0};
  while (knots.back() < last) {
    const int from = knots.back();
    double xlo = rowDx[from], xhi = xlo, ylo = rowDy[from], yhi = ylo;
    int to = from + 1;
    for (; to <= last; ++to) {
      xlo = std::min(xlo, rowDx[to]), xhi = std::max(xhi, rowDx[to]);
      ylo = std::min(ylo, rowDy[to]), yhi = std::max(yhi, rowDy[to]);
      if (xhi > spread * xlo || yhi > spread * ylo) break;
    }
    knots.push_back(std::max(from + 1, to - 1));
  }
  return knots;
}

HorizonField latitudeTrueHorizons(const HorizonMethod& method, const Heightfield& f,
                                  std::span<const double> rowDx, std::span<const double> rowDy,
                                  const HorizonOptions& o, double tolerance, Executor& ex) {
  if (rowDx.size() != static_cast<std::size_t>(f.height()))
    throw InvalidInput("latitude knots: one cell size per row of the field is needed");
  const auto knots = latitudeKnots(rowDx, rowDy, tolerance);
  const double reach = horizonReach(f, o);
  auto runAt = [&](int j) {
    const Heightfield at = f.withCellSize(rowDx[knots[j]], rowDy[knots[j]]);
    // Knot j is blended into rows (knots[j - 1], knots[j + 1]) only: with a finite reach it
    // runs on those rows and as many more each side as rays reach (a global raster has
    // hundreds of knots near its poles), and the rest of its result is never read.
    const double rows = std::ceil(reach / at.dy()) + 1;
    const int lo = j == 0 ? 0 : knots[j - 1], hi = knots[std::min<std::size_t>(j + 1, knots.size() - 1)];
    if (!(rows < f.height())) return method.compute(at, o, ex);
    const int y0 = std::max(0, lo - static_cast<int>(rows));
    const int y1 = std::min(f.height(), hi + 1 + static_cast<int>(rows));
    if (y1 - y0 >= f.height()) return method.compute(at, o, ex);
    const HorizonField band = method.compute(at.crop(0, y0, f.width(), y1 - y0), o, ex);
    HorizonField out(band.directions(), f.width(), f.height());
    for (int k = 0; k < band.directions(); ++k) {
      out.setAzimuth(k, band.azimuth(k));
      const auto to = out.plane(k);
      std::fill(to.begin(), to.end(), 0.0f);  // weight 0 there (blendRuns)
      std::copy(band.plane(k).begin(), band.plane(k).end(),
                to.begin() + static_cast<std::ptrdiff_t>(f.index(0, y0)));
    }
    return out;
  };
  if (knots.size() == 1) return runAt(0);
  // Each row's place between its two knots.
  std::vector<float> place(f.size());
  std::size_t j = 0;
  for (int r = 0; r < f.height(); ++r) {
    while (j + 2 < knots.size() && r > knots[j + 1]) ++j;
    const float t = static_cast<float>(j) +
                    static_cast<float>(r - knots[j]) / static_cast<float>(knots[j + 1] - knots[j]);
    std::fill_n(place.begin() + static_cast<std::ptrdiff_t>(f.index(0, r)), f.width(), t);
  }
  return blendRuns(static_cast<int>(knots.size()), place, runAt, ex);
}

}  // namespace terralux
