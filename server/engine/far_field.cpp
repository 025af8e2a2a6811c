#include "engine/far_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/errors.h"
#include "engine/horizon_methods.h"

namespace terralux {

namespace {

// Samples read from a level whose cell is at most step / kOversample: coarser levels smooth
// peaks away and bias horizons low (measured in far_field_test.cpp).
constexpr double kOversample = 2;
constexpr double kNone = -1e6;  // slope of "no far terrain": atan gives -pi/2

// Evaluation positions along one axis: 0, s, 2s, ... and always the last sample.
std::vector<int> evaluationPositions(int n, int spacing) {
  std::vector<int> p;
  for (int i = 0; i < n - 1; i += spacing) p.push_back(i);
  p.push_back(n - 1);
  return p;
}

// The far horizon of one point as its steepest slope (tan of the angle) and where it lies.
struct FarSlope {
  double slope = kNone;
  double distance = 1;
};

// Column x of level l (col0 removed) moved by whole turns into l's window where l wraps, so
// that a ray crossing the antimeridian goes on on the other side.
double wrappedColumn(const HeightLevel& l, double x) {
  if (l.wrap <= 0) return x;
  const int w = l.field->width();
  const double last = l.wrap == w ? w : w - 1;  // a whole level's seam cell is inside it
  double c = x + l.col0;
  c -= l.wrap * std::floor(c / l.wrap);  // the level's column, in [0, wrap)
  for (const double turns : {0.0, -1.0, 1.0}) {
    const double candidate = c + turns * l.wrap - l.col0;
    if (candidate >= 0 && candidate <= last) return candidate;
  }
  return x;
}

// Bilinear height of level l at (x, y); on a whole level that wraps, the cell past its last
// column is the one between its last and first.
double levelHeight(const HeightLevel& l, double x, double y) {
  const int w = l.field->width();
  if (l.wrap == w && x > w - 1) {
    const double a = detail::bilinear(*l.field, w - 1, y), b = detail::bilinear(*l.field, 0, y);
    return a + (x - (w - 1)) * (b - a);
  }
  return detail::bilinear(*l.field, x, y);
}

// The distances a far-field ray samples, the same for every ray of one call: from
// far.near_distance outwards in steps that grow with the distance, and the level each reads.
struct FarSteps {
  std::vector<double> t;
  std::vector<std::size_t> level;  // the finest level whose cell suits the step
};

FarSteps farSteps(const std::vector<HeightLevel>& levels, double baseDx, double baseDy,
                  int window_factor, const FarFieldOptions& far, const HorizonOptions& options) {
  const double cell = std::min(baseDx, baseDy);
  // Around a level that wraps, a straight ray east or west would go on for ever (one turn of
  // its row at most); paths say when theirs come back.
  double reach = options.max_distance;
  if (far.paths) reach = std::min(reach, far.paths->turn());
  else
    for (const HeightLevel& l : levels)
      if (l.wrap > 0) reach = std::min(reach, static_cast<double>(l.wrap) * l.factor * baseDx);
  // A ray that never leaves the terrain still ends: a level has finitely many samples.
  double across = 0;
  for (const HeightLevel& l : levels)
    across = std::max(across, (l.field->width() + l.field->height() +
                               2.0 * (std::abs(l.col0) + std::abs(l.row0))) *
                                  l.factor * std::max(baseDx, baseDy));
  reach = std::min(reach, 2 * across);
  FarSteps s;
  std::size_t level = 0;
  for (double t = far.near_distance; t <= reach;) {
    const double step = std::max(t / far.steps_per_octave, cell * window_factor);
    while (level + 1 < levels.size() && levels[level + 1].factor * cell * kOversample <= step)
      ++level;
    s.t.push_back(t);
    s.level.push_back(level);
    t += step;
  }
  return s;
}

// One ray's base-sample offsets at the steps' distances, found as far as its rays get: paths
// may cost more than the march (a geodesic position: about 140 ns), and most rays leave the
// terrain well before the last step.
class FarRay {
 public:
  FarRay(const FarSteps& s, const FarFieldOptions& far, double baseDx, double baseDy)
      : s_(s), paths_(far.paths), baseDx_(baseDx), baseDy_(baseDy) {}
  void start(double baseRow, double azimuth) {
    row_ = baseRow;
    azimuth_ = azimuth;
    dcol_.clear();
    drow_.clear();
  }
  double dcol(std::size_t i) {
    while (i >= dcol_.size()) extend();
    return dcol_[i];
  }
  double drow(std::size_t i) { return drow_[i]; }  // after dcol(i)

 private:
  void extend() {
    constexpr std::size_t kChunk = 32;
    const std::size_t from = dcol_.size(), to = std::min(s_.t.size(), from + kChunk);
    dcol_.resize(to);
    drow_.resize(to);
    const std::span<const double> t(s_.t.data() + from, to - from);
    if (paths_) {
      paths_->offsets(row_, azimuth_, t, std::span(dcol_).subspan(from),
                      std::span(drow_).subspan(from));
      return;
    }
    double vx = std::sin(azimuth_) / baseDx_, vy = -std::cos(azimuth_) / baseDy_;  // per m
    if (std::fabs(vx) < 1e-12 / baseDx_) vx = 0;
    if (std::fabs(vy) < 1e-12 / baseDy_) vy = 0;
    for (std::size_t j = from; j < to; ++j) {
      dcol_[j] = s_.t[j] * vx;
      drow_[j] = s_.t[j] * vy;
    }
  }
  const FarSteps& s_;
  const FarRayPaths* paths_;
  double baseDx_, baseDy_, row_ = 0, azimuth_ = 0;
  std::vector<double> dcol_, drow_;
};

// The steepest slope beyond far.near_distance from base point (bx, by) at height h0 along
// one ray, over the levels (finest first).
FarSlope steepestFarSlope(const std::vector<HeightLevel>& levels, const FarSteps& s,
                          FarRay& ray, double bx, double by, double h0, double drop) {
  FarSlope best;
  std::size_t level = 0;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    const double t = s.t[i];
    const double dcol = ray.dcol(i), drow = ray.drow(i);
    if (std::isnan(dcol)) continue;  // no terrain here, more beyond
    level = std::max(level, s.level[i]);
    // Rays run outwards, so a level's window once left is left for good.
    double x = 0, y = 0;
    for (; level < levels.size(); ++level) {
      const HeightLevel& l = levels[level];
      x = wrappedColumn(l, (bx + dcol) / l.factor - l.col0);
      y = (by + drow) / l.factor - l.row0;
      const double last = l.wrap == l.field->width() ? l.wrap : l.field->width() - 1;
      if (x >= 0 && y >= 0 && x <= last && y <= l.field->height() - 1) break;
    }
    if (level == levels.size()) break;  // beyond the terrain
    const double slope = (levelHeight(levels[level], x, y) - drop * t * t - h0) / t;
    if (slope > best.slope) best = {slope, t};
  }
  return best;
}

void checkFarOptions(const FarFieldOptions& far) {
  if (far.steps_per_octave < 1 || far.spacing < 0 || !(far.near_distance > 0))
    throw InvalidInput("far field: steps_per_octave >= 1, spacing >= 0, near_distance > 0");
}

}  // namespace

double farHorizon(const std::vector<HeightLevel>& levels, double baseCol, double baseRow,
                  double height, double azimuth, double baseDx, double baseDy, int windowFactor,
                  const FarFieldOptions& far, const HorizonOptions& options) {
  checkFarOptions(far);
  const FarSteps s = farSteps(levels, baseDx, baseDy, windowFactor, far, options);
  FarRay ray(s, far, baseDx, baseDy);
  ray.start(baseRow, azimuth);
  return std::atan(
      steepestFarSlope(levels, s, ray, baseCol, baseRow, height, options.dropCoefficient()).slope);
}

void addFarField(HorizonField& horizons, const Heightfield& window, int base_col, int base_row,
                 int window_factor, const std::vector<HeightLevel>& levels,
                 const FarFieldOptions& far, const HorizonOptions& options, Executor& executor) {
  if (levels.empty()) return;
  checkFarOptions(far);
  const int w = window.width(), h = window.height(), d = horizons.directions();
  const int spacing =
      far.spacing > 0
          ? far.spacing
          : std::clamp(static_cast<int>(far.near_distance /
                                        (8 * std::min(window.dx(), window.dy()))),
                       2, 16);
  const double baseDx = window.dx() / window_factor, baseDy = window.dy() / window_factor;
  const std::vector<int> cols = evaluationPositions(w, spacing);
  const std::vector<int> rows = evaluationPositions(h, spacing);
  const std::size_t nc = cols.size(), nr = rows.size();
  std::vector<FarSlope> at(nc * nr * d);

  // March each direction outwards from near_distance in steps that grow with the distance;
  // a ray's path depends on its row and azimuth only, so it serves the whole row.
  const FarSteps steps = farSteps(levels, baseDx, baseDy, window_factor, far, options);
  const double drop = options.dropCoefficient();
  executor.parallelFor(nr, [&](std::size_t begin, std::size_t end) {
    FarRay ray(steps, far, baseDx, baseDy);
    for (std::size_t j = begin; j < end; ++j) {
      const double by = base_row + static_cast<double>(rows[j]) * window_factor;
      for (int k = 0; k < d; ++k) {
        ray.start(by, horizons.azimuth(k));
        for (std::size_t i = 0; i < nc; ++i) {
          const double bx = base_col + static_cast<double>(cols[i]) * window_factor;
          at[(j * nc + i) * d + k] =
              steepestFarSlope(levels, steps, ray, bx, by, window.at(cols[i], rows[j]), drop);
        }
      }
    }
  });

  // Interpolate to every sample, moving each corner's slope to the sample's own height.
  std::vector<int> cellOfCol(w), cellOfRow(h);
  for (std::size_t i = 0, c = 0; c < static_cast<std::size_t>(w); ++c) {
    while (i + 2 < nc && static_cast<int>(c) >= cols[i + 1]) ++i;
    cellOfCol[c] = static_cast<int>(i);
  }
  for (std::size_t j = 0, r = 0; r < static_cast<std::size_t>(h); ++r) {
    while (j + 2 < nr && static_cast<int>(r) >= rows[j + 1]) ++j;
    cellOfRow[r] = static_cast<int>(j);
  }
  executor.parallelFor(static_cast<std::size_t>(h), [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r)
      for (int c = 0; c < w; ++c) {
        if (window.isVoid(c, static_cast<int>(r))) continue;
        const int i = cellOfCol[c], j = cellOfRow[r];
        const int i1 = std::min<int>(i + 1, static_cast<int>(nc) - 1);
        const int j1 = std::min<int>(j + 1, static_cast<int>(nr) - 1);
        const double fx = i1 == i ? 0.0 : double(c - cols[i]) / (cols[i1] - cols[i]);
        const double fy = j1 == j ? 0.0 : double(static_cast<int>(r) - rows[j]) / (rows[j1] - rows[j]);
        const double hs = window.at(c, static_cast<int>(r));
        const std::size_t texel = r * static_cast<std::size_t>(w) + c;
        const int ci[4] = {i, i1, i, i1}, rj[4] = {j, j, j1, j1};
        const double wt[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
        for (int k = 0; k < d; ++k) {
          double slope = 0;
          for (int q = 0; q < 4; ++q) {
            const FarSlope& s = at[(static_cast<std::size_t>(rj[q]) * nc + ci[q]) * d + k];
            const double own = s.slope <= kNone
                                   ? kNone
                                   : s.slope + (window.at(cols[ci[q]], rows[rj[q]]) - hs) / s.distance;
            slope += wt[q] * own;
          }
          float& out = horizons.plane(k)[texel];
          out = std::max(out, static_cast<float>(std::atan(slope)));
        }
      }
  });
}

Heightfield halveResolution(const Heightfield& f) {
  const int w = (f.width() + 1) / 2, h = (f.height() + 1) / 2;
  std::vector<float> heights(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      double sum = 0, weight = 0;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = 2 * r + dr, cc = 2 * c + dc;
          if (rr < 0 || cc < 0 || rr >= f.height() || cc >= f.width()) continue;
          const double k = (2 - std::abs(dr)) * (2 - std::abs(dc));
          sum += k * f.at(cc, rr);
          weight += k;
        }
      heights[static_cast<std::size_t>(r) * w + c] = static_cast<float>(sum / weight);
    }
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c)
      if (f.isVoid(std::min(2 * c, f.width() - 1), std::min(2 * r, f.height() - 1)))
        heights[static_cast<std::size_t>(r) * w + c] = NAN;
  return Heightfield(w, h, f.dx() * 2, f.dy() * 2, std::move(heights));
}

HeightPyramid::HeightPyramid(const Heightfield& base, int minSide) {
  fields.push_back(halveResolution(base));
  while (std::max(fields.back().width(), fields.back().height()) > minSide)
    fields.push_back(halveResolution(fields.back()));
  for (std::size_t i = 0; i < fields.size(); ++i)
    levels.push_back({&fields[i], 2 << i});
}

HorizonField nearAndFarHorizons(const HorizonMethod& method, const Heightfield& near, int x0,
                                int y0, int w, int h, int base_col, int base_row,
                                int window_factor, const std::vector<HeightLevel>& levels,
                                const FarFieldOptions& far, const HorizonOptions& options,
                                Executor& executor) {
  if (x0 < 0 || y0 < 0 || w <= 0 || h <= 0 || x0 + w > near.width() || y0 + h > near.height())
    throw InvalidInput("near and far horizons: region outside the near window");
  const HorizonField all = method.compute(near, options, executor);
  HorizonField out(all.directions(), w, h);
  for (int k = 0; k < all.directions(); ++k) {
    out.setAzimuth(k, all.azimuth(k));
    for (int r = 0; r < h; ++r)
      std::copy_n(all.plane(k).data() + near.index(x0, y0 + r), w,
                  out.plane(k).data() + static_cast<std::size_t>(r) * w);
  }
  // The far field sees the region's own heights, so it needs the region as a heightfield.
  const Heightfield region = near.crop(x0, y0, w, h);
  addFarField(out, region, base_col + x0 * window_factor, base_row + y0 * window_factor,
              window_factor, levels, far, options, executor);
  return out;
}

}  // namespace terralux
