#include "engine/horizon.h"

#include <algorithm>
#include <cmath>

#include "engine/horizon_methods.h"
#include "engine/sweep_near_field.h"

namespace terralux {

void HorizonOptions::validate() const {
  if (directions < 4)
    throw InvalidInput("horizon: at least 4 directions are needed, got " +
                       std::to_string(directions));
  if (!(max_distance > 0))
    throw InvalidInput("horizon: max distance must be > 0 metres, got " +
                       std::to_string(max_distance));
  if (!(refraction >= 0 && refraction < 1))
    throw InvalidInput("horizon: refraction coefficient must be in [0, 1), got " +
                       std::to_string(refraction));
  if (!(std::isfinite(earth_radius) && earth_radius > 0))
    throw InvalidInput("horizon: earth radius must be finite and > 0");
  if (!(reference_step > 0 && reference_step <= 1))
    throw InvalidInput("horizon: reference step must be in (0, 1] cells");
  if (!(scan_cells >= 1)) throw InvalidInput("horizon: scan distance must be >= 1 cell");
  if (!(std::fabs(azimuth_offset) <= 2 * kPi))
    throw InvalidInput("horizon: azimuth offset must be in [-2 pi, 2 pi] radians");
}

HorizonField::HorizonField(int directions, int width, int height, double offset)
    : directions_(directions), width_(width), height_(height), azimuths_(directions),
      angles_(makeBigArray<float>(static_cast<std::size_t>(directions) * width * height)) {
  for (int k = 0; k < directions; ++k) azimuths_[k] = offset + 2 * kPi * k / directions;
}

HorizonField::HorizonField(const HorizonField& o)
    : HorizonField(o.directions_, o.width_, o.height_) {
  azimuths_ = o.azimuths_;
  std::copy(o.angles_.get(), o.angles_.get() + directions_ * texels(), angles_.get());
}

HorizonField& HorizonField::operator=(const HorizonField& o) {
  if (this != &o) *this = HorizonField(o);
  return *this;
}

float HorizonField::interpolated(double azimuth, std::size_t texel) const {
  const double step = 2 * kPi / directions_;
  double u = std::fmod(azimuth - (directions_ > 0 ? azimuths_[0] : 0.0), 2 * kPi);
  if (u < 0) u += 2 * kPi;
  u /= step;
  int k0 = static_cast<int>(u);
  const double f = u - k0;
  k0 %= directions_;
  const int k1 = (k0 + 1) % directions_;
  const float h0 = angles_[k0 * texels() + texel], h1 = angles_[k1 * texels() + texel];
  return static_cast<float>(h0 + f * (h1 - h0));
}

double referenceHorizon(const Heightfield& f, int col, int row, double azimuth,
                        const HorizonOptions& o) {
  // Direction in grid units per metre: columns run east, rows run south.
  double vx, vy;
  detail::gridDirection(f, azimuth, vx, vy);
  const double limit = std::min(o.max_distance,
                                detail::distanceToEdge(col, row, vx, vy, f.width(), f.height()));
  const double z0 = f.at(col, row), drop = o.dropCoefficient();
  // Samples: every crossing of a column or row line (where the bilinear surface has its
  // kinks) and sub-cell steps in between. The march starts at the first crossing of the major
  // axis: inside the texel's own cell the bilinear surface only repeats the texel's own slope,
  // which lighting takes from the normal (the tangent-plane clamp).
  const double inf = std::numeric_limits<double>::infinity();
  const double colStep = vx != 0 ? 1.0 / std::fabs(vx) : inf;  // metres between crossings
  const double rowStep = vy != 0 ? 1.0 / std::fabs(vy) : inf;
  const double subStep = o.reference_step * std::min(f.dx(), f.dy());
  const double start = std::min(colStep, rowStep);
  // Between two samples the ray stays in one cell, where the bilinear surface along it is a
  // parabola: its top is found exactly (from the height midway), not by the sub-steps.
  double nextCol = colStep, nextRow = rowStep, nextSub = start;
  double best = -inf, lastD = 0, lastZ = 0;
  auto height = [&](double d) {
    const double x = std::clamp(col + vx * d, 0.0, f.width() - 1.0);
    const double y = std::clamp(row + vy * d, 0.0, f.height() - 1.0);
    return detail::bilinear(f, x, y);
  };
  auto visit = [&](double d) {
    const double z = height(d);
    best = std::max(best, (z - z0 - drop * d * d) / d);
    // (Crossings that coincide but for rounding make a segment too short for a parabola.)
    if (lastD > 0 && d - lastD > 1e-4 * subStep) {
      const double length = d - lastD, zMid = height(0.5 * (lastD + d));
      const double c = 2 * (lastZ + z - 2 * zMid) / (length * length);
      best = std::max(best, detail::parabolaPeakSlope(lastD, lastZ, d, z, 1 / length, c, z0, drop));
    }
    lastD = d;
    lastZ = z;
  };
  for (;;) {
    const double d = std::min({nextCol, nextRow, nextSub});
    if (d > limit * (1 + 1e-12)) break;
    if (d == nextCol) nextCol += colStep;
    if (d == nextRow) nextRow += rowStep;
    if (d == nextSub) nextSub += subStep;
    if (d >= start) visit(d);
  }
  // The ray's end (a radius short of the edge) is a sample too, as the sweep's cut is.
  if (limit >= start && limit - lastD > 1e-4 * subStep) visit(limit);
  return std::atan(best);  // atan(-inf) = -pi/2: nothing in range
}

namespace {

void markVoids(const Heightfield& field, HorizonField& out) {
  if (!field.hasVoids()) return;
  const auto mask = field.voidMask();
  for (int k = 0; k < out.directions(); ++k) {
    auto p = out.plane(k);
    for (std::size_t i = 0; i < p.size(); ++i)
      if (mask[i]) p[i] = std::numeric_limits<float>::quiet_NaN();
  }
}

}  // namespace

std::vector<float> HorizonMethod::computeAlong(const Heightfield& f, const HorizonOptions& o,
                                               double azimuth, Executor& ex) const {
  return compute(f, o.turnedOnto(azimuth), ex).planeCopy(0);
}

namespace {

class ReferenceMethod final : public HorizonMethod {
 public:
  std::string_view name() const override { return "reference"; }
  bool exact() const override { return true; }
  std::string_view description() const override {
    return "ray march in sub-cell steps over bilinear heights; slow, the ground truth";
  }
  HorizonField compute(const Heightfield& f, const HorizonOptions& o,
                       Executor& ex) const override {
    o.validate();
    HorizonField out(o.directions, f.width(), f.height(), o.azimuth_offset);
    ex.parallelFor(static_cast<std::size_t>(f.height()), [&](std::size_t r0, std::size_t r1) {
      for (std::size_t r = r0; r < r1; ++r)
        for (int c = 0; c < f.width(); ++c)
          for (int k = 0; k < o.directions; ++k)
            out.plane(k)[f.index(c, static_cast<int>(r))] = static_cast<float>(
                referenceHorizon(f, c, static_cast<int>(r), out.azimuth(k), o));
    });
    markVoids(f, out);
    return out;
  }
};

class SweepMethod final : public HorizonMethod {
 public:
  std::string_view name() const override { return "sweep"; }
  bool exact() const override { return true; }
  std::string_view description() const override {
    return "convex-hull sweep along parallel lines; O(texels) per direction, any max distance";
  }
  HorizonField compute(const Heightfield& f, const HorizonOptions& o,
                       Executor& ex) const override {
    o.validate();
    HorizonField out(o.directions, f.width(), f.height(), o.azimuth_offset);
    std::vector<double> azimuths(o.directions);
    std::vector<std::span<float>> planes(o.directions);
    for (int k = 0; k < o.directions; ++k) {
      azimuths[k] = out.azimuth(k);
      planes[k] = out.plane(k);
    }
    detail::sweepDirections(f, azimuths, o.dropCoefficient(), planes, ex, o.max_distance);
    markVoids(f, out);
    return out;
  }
  std::vector<float> computeAlong(const Heightfield& f, const HorizonOptions& o, double azimuth,
                                  Executor& ex) const override {
    o.validate();
    std::vector<float> out(f.size());
    const std::span<float> plane(out);
    detail::sweepDirections(f, std::span<const double>(&azimuth, 1), o.dropCoefficient(),
                            std::span<const std::span<float>>(&plane, 1), ex, o.max_distance);
    if (f.hasVoids()) {
      const auto mask = f.voidMask();
      for (std::size_t i = 0; i < out.size(); ++i)
        if (mask[i]) out[i] = std::numeric_limits<float>::quiet_NaN();
    }
    return out;
  }
};

double scanDistance(const Heightfield& f, const HorizonOptions& o) {
  return std::isfinite(o.max_distance) ? o.max_distance
                                       : o.scan_cells * std::max(f.dx(), f.dy());
}

class ScanMethod final : public HorizonMethod {
 public:
  std::string_view name() const override { return "scan"; }
  bool exact() const override { return false; }
  std::string_view description() const override {
    return "march one cell at a time to a short distance (max distance, default 32 cells)";
  }
  HorizonField compute(const Heightfield& f, const HorizonOptions& o,
                       Executor& ex) const override {
    o.validate();
    HorizonField out(o.directions, f.width(), f.height(), o.azimuth_offset);
    for (int k = 0; k < o.directions; ++k)
      detail::scanDirection(f, out.azimuth(k), scanDistance(f, o), o.dropCoefficient(),
                            out.plane(k), ex);
    markVoids(f, out);
    return out;
  }
};

// The seed's configuration (Hoffman and Mitchell): 8 directions; the two nearest the sun's
// path are swept over the full distance, the other six scanned short.
class SeedMethod final : public HorizonMethod {
 public:
  std::string_view name() const override { return "seed"; }
  bool exact() const override { return false; }
  std::string_view description() const override {
    return "8 directions: the two along the sun's path full distance, six short";
  }
  HorizonField compute(const Heightfield& f, const HorizonOptions& o,
                       Executor& ex) const override {
    o.validate();
    constexpr int kDirections = 8;
    HorizonField out(kDirections, f.width(), f.height(), o.azimuth_offset);
    for (int k = 0; k < kDirections; ++k) {
      bool far = false;
      for (double az : o.seed_far_azimuths) {
        const int nearest =
            static_cast<int>(std::lround((az - degrees(o.azimuth_offset)) / 45.0)) % kDirections;
        far |= (nearest + kDirections) % kDirections == k;
      }
      if (far)
        detail::sweepDirection(f, out.azimuth(k), o.dropCoefficient(), out.plane(k), ex);
      else
        detail::scanDirection(f, out.azimuth(k), scanDistance(f, o), o.dropCoefficient(),
                              out.plane(k), ex);
    }
    markVoids(f, out);
    return out;
  }
};

}  // namespace

std::vector<std::string> horizonMethodNames() { return {"reference", "sweep", "scan", "seed"}; }

std::vector<std::string> exactHorizonMethodNames() {
  std::vector<std::string> out;
  for (const auto& n : horizonMethodNames())
    if (makeHorizonMethod(n)->exact()) out.push_back(n);
  return out;
}

std::unique_ptr<HorizonMethod> makeHorizonMethod(std::string_view name) {
  if (name == "reference") return std::make_unique<ReferenceMethod>();
  if (name == "sweep") return std::make_unique<SweepMethod>();
  if (name == "scan") return std::make_unique<ScanMethod>();
  if (name == "seed") return std::make_unique<SeedMethod>();
  std::string known;
  for (const auto& n : horizonMethodNames()) known += (known.empty() ? "" : ", ") + n;
  throw InvalidInput("unknown horizon method '" + std::string(name) + "' (known: " + known + ")");
}

double horizonReach(const Heightfield& f, const HorizonOptions& o) {
  if (std::isfinite(o.max_distance)) return o.max_distance;
  if (!o.curvature) return std::numeric_limits<double>::infinity();
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (float v : f.heights()) lo = std::min(lo, v), hi = std::max(hi, v);
  // A point at d >= D rises at most dH / D - D / 2R; one the ray met at s in [D/4, D/2] at
  // least -dH / s - s / 2R >= -4 dH / D - D / 4R; the first is lower once D^2 > 20 R dH.
  // Four cells at least, so that a sample lies in [D/4, D/2] whatever the direction.
  const double dH = std::max(0.0, static_cast<double>(hi) - lo);
  return std::max(std::sqrt(20 * o.effectiveRadius() * dH), 4 * std::max(f.dx(), f.dy()));
}

}  // namespace terralux
