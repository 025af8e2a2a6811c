#include "engine/true_azimuth.h"

#include "engine/blended_runs.h"

#include <algorithm>
#include <cmath>

namespace terralux {

ConvergenceMap::ConvergenceMap(int width, int height, int step, std::vector<double> samples)
    : width_(width), height_(height), step_(step), cols_(latticeSize(width, step)),
      rows_(latticeSize(height, step)), samples_(std::move(samples)) {
  if (width < 1 || height < 1 || step < 1)
    throw InvalidInput("convergence map: grid and step must be >= 1");
  if (samples_.size() != static_cast<std::size_t>(cols_) * rows_)
    throw InvalidInput("convergence map: expected " + std::to_string(cols_ * rows_) +
                       " samples, got " + std::to_string(samples_.size()));
  for (double g : samples_)
    if (!std::isfinite(g)) throw InvalidInput("convergence map: a sample is not finite");
}

ConvergenceMap ConvergenceMap::constant(int width, int height, double gamma) {
  const int step = std::max(width, height);
  return ConvergenceMap(width, height, step,
                        std::vector<double>(static_cast<std::size_t>(latticeSize(width, step)) *
                                                latticeSize(height, step),
                                            gamma));
}

double ConvergenceMap::at(int col, int row) const {
  // The lattice cell holding (col, row) and the position inside it.
  auto locate = [&](int v, int n, int count, int& i, double& f) {
    i = std::min(v / step_, std::max(count - 2, 0));
    const int a = latticePosition(i, n, step_), b = latticePosition(i + 1, n, step_);
    f = count > 1 && b > a ? static_cast<double>(v - a) / (b - a) : 0.0;
  };
  int i = 0, j = 0;
  double fx = 0, fy = 0;
  locate(col, width_, cols_, i, fx);
  locate(row, height_, rows_, j, fy);
  const int i1 = std::min(i + 1, cols_ - 1), j1 = std::min(j + 1, rows_ - 1);
  auto s = [&](int a, int b) { return samples_[static_cast<std::size_t>(b) * cols_ + a]; };
  const double top = s(i, j) + fx * (s(i1, j) - s(i, j));
  const double bottom = s(i, j1) + fx * (s(i1, j1) - s(i, j1));
  return top + fy * (bottom - top);
}

double ConvergenceMap::min() const { return *std::min_element(samples_.begin(), samples_.end()); }
double ConvergenceMap::max() const { return *std::max_element(samples_.begin(), samples_.end()); }

int trueAzimuthRuns(const ConvergenceMap& gamma, double tolerance) {
  const double range = gamma.max() - gamma.min();
  return range <= 2 * tolerance ? 1 : 1 + static_cast<int>(std::ceil(range / (2 * tolerance)));
}

HorizonField trueAzimuthHorizons(const HorizonMethod& method, const Heightfield& f,
                                 HorizonOptions o, const ConvergenceMap& gamma, double tolerance,
                                 Executor& ex) {
  if (gamma.width() != f.width() || gamma.height() != f.height())
    throw InvalidInput("true azimuths: the convergence map does not match the field");
  if (!(tolerance > 0)) throw InvalidInput("true azimuths: tolerance must be > 0 radians");
  const int runs = trueAzimuthRuns(gamma, tolerance);
  const double lo = gamma.min(), hi = gamma.max();
  auto labelTrue = [](HorizonField& h) {
    for (int k = 0; k < h.directions(); ++k) h.setAzimuth(k, 2 * kPi * k / h.directions());
  };
  if (runs == 1) {
    o.azimuth_offset = -(lo + hi) / 2;  // grid = true - gamma
    HorizonField out = method.compute(f, o, ex);
    labelTrue(out);
    return out;
  }
  // Each texel's place t in [0, runs - 1] between the lattice convergences lo .. hi.
  const int intervals = runs - 1;
  const double spacing = (hi - lo) / intervals;
  std::vector<float> place(f.size());
  ex.parallelFor(static_cast<std::size_t>(f.height()), [&](std::size_t r0, std::size_t r1) {
    for (std::size_t r = r0; r < r1; ++r)
      for (int c = 0; c < f.width(); ++c)
        place[f.index(c, static_cast<int>(r))] = static_cast<float>(std::clamp(
            (gamma.at(c, static_cast<int>(r)) - lo) / spacing, 0.0, double(intervals)));
  });
  HorizonField out = blendRuns(runs, place, [&](int j) {
    o.azimuth_offset = -(lo + j * spacing);  // grid = true - gamma
    return method.compute(f, o, ex);
  }, ex);
  labelTrue(out);
  return out;
}

}  // namespace terralux
