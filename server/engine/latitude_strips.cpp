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
  auto runAt = [&](int j) {
    return method.compute(f.withCellSize(rowDx[knots[j]], rowDy[knots[j]]), o, ex);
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
