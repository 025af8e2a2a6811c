// Horizon angles: for each sample and each of D azimuths, the largest elevation angle at which
// terrain is seen. Several methods (exact and fast) sit behind one interface so that their
// speed and error can be compared side by side.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/big_buffer.h"
#include "engine/executor.h"
#include "engine/heightfield.h"
#include "engine/math.h"

namespace terralux {

struct HorizonOptions {
  // Number of equally spaced azimuths k * 360 / D, clockwise from north; D >= 4.
  int directions = 16;
  // Search limit along each ray (metres, > 0); infinity = up to the edge of the field.
  // Every method honours it but seed's two directions along the sun's path (full distance).
  double max_distance = std::numeric_limits<double>::infinity();
  // Earth curvature: a point at distance d drops by d^2 / (2 R_eff), R_eff = R / (1 - k).
  bool curvature = false;
  double refraction = 0.13;          // k, dimensionless, in [0, 1)
  double earth_radius = 6371008.8;   // R (metres), mean radius of the WGS 84 ellipsoid
  // reference: ray-march step as a fraction of the smaller cell size, in (0, 1].
  double reference_step = 0.25;
  // scan (and the short directions of seed): search distance in cells when max_distance is
  // infinite.
  double scan_cells = 32;
  // seed: azimuths (degrees) of the sun's path, scanned over the full distance.
  std::array<double, 2> seed_far_azimuths = {90.0, 270.0};
  // Grid azimuth of direction 0 (radians, in [-2 pi, 2 pi]): direction k runs at
  // azimuth_offset + k * 2 pi / D. 0 but where a caller wants other azimuths on the same grid
  // (true azimuths on a projected raster: see true_azimuth.h).
  double azimuth_offset = 0;

  double effectiveRadius() const { return earth_radius / (1.0 - refraction); }
  // These options with the fewest directions (4) and direction 0 at `azimuth` (radians): for
  // the horizons along one azimuth by a computation of whole fields (computeAlong's default,
  // and the callers that wrap a method: latitude strips, far fields).
  HorizonOptions turnedOnto(double azimuth) const {
    HorizonOptions turned = *this;
    turned.directions = 4;
    turned.azimuth_offset = std::fmod(azimuth, 2 * kPi);
    return turned;
  }
  // 1 / (2 R_eff), or 0 without curvature: the drop of a point at distance d is d^2 times this.
  double dropCoefficient() const { return curvature ? 0.5 / effectiveRadius() : 0.0; }
  // Throws InvalidInput naming the first bad value.
  void validate() const;
};

// Horizon angles (radians, in [-pi/2, pi/2]) for D azimuths over a width x height grid,
// stored as one plane per direction. -pi/2 means no terrain within range in that direction
// (a ray that leaves the grid at once). Voids hold NaN.
class HorizonField {
 public:
  HorizonField() = default;
  // Values are left unset: the caller writes every plane. Direction k at azimuth
  // offset + k * 2 pi / D (radians).
  HorizonField(int directions, int width, int height, double offset = 0);
  HorizonField(HorizonField&&) = default;
  HorizonField& operator=(HorizonField&&) = default;
  HorizonField(const HorizonField& other);
  HorizonField& operator=(const HorizonField& other);

  int directions() const { return directions_; }
  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t texels() const { return static_cast<std::size_t>(width_) * height_; }
  // Azimuth of direction k (radians, clockwise from north). Directions may be any set of
  // azimuths; the methods use azimuth_offset + k * 2 pi / D.
  double azimuth(int k) const { return azimuths_[k]; }
  void setAzimuth(int k, double azimuth) { azimuths_[k] = azimuth; }

  std::span<float> plane(int k) { return {angles_.get() + k * texels(), texels()}; }
  std::span<const float> plane(int k) const { return {angles_.get() + k * texels(), texels()}; }
  std::vector<float> planeCopy(int k) const {
    const auto p = plane(k);
    return {p.begin(), p.end()};
  }
  float at(int k, int col, int row) const {
    return angles_[k * texels() + static_cast<std::size_t>(row) * width_ + col];
  }
  // The horizon at any azimuth, interpolated linearly between the two neighbouring directions
  // (requires equally spaced azimuths azimuth(0) + k * 2 pi / D).
  float interpolated(double azimuth, std::size_t texel) const;

 private:
  int directions_ = 0, width_ = 0, height_ = 0;
  std::vector<double> azimuths_;
  // Not zeroed on allocation: every method writes every value (gigabytes for big tiles).
  std::unique_ptr<float[], BigDeleter> angles_;
};

class HorizonMethod {
 public:
  virtual ~HorizonMethod() = default;
  virtual std::string_view name() const = 0;
  // One line on what the method does and costs, for --help and the docs.
  virtual std::string_view description() const = 0;
  // Exact: the horizons of the whole surface up to the method's own small error (full
  // distance, every direction asked for), so a lightmap from them is the lightmap; the
  // others trade distance or directions for speed.
  virtual bool exact() const = 0;
  // Horizons of every sample of `field` (voids filled for occlusion, NaN in the output).
  virtual HorizonField compute(const Heightfield& field, const HorizonOptions& options,
                               Executor& executor) const = 0;
  // The horizons of every sample along one grid azimuth (radians; NaN on voids), the values
  // compute gives a direction there (options.directions and azimuth_offset aside): for the
  // sun's own azimuth, which a lightmap otherwise interpolates between two directions. By
  // default compute at 4 directions turned onto it; the sweep walks the one direction only.
  virtual std::vector<float> computeAlong(const Heightfield& field, const HorizonOptions& options,
                                          double azimuth, Executor& executor) const;
};

// How far (metres) rays must reach for the horizons of `field` to be those of unlimited rays:
// max_distance when finite; with curvature, sqrt(20 R_eff dH) (dH the field's height range,
// at least 4 cells), past which no terrain rises above what the ray met at a quarter to a
// half of that distance (docs/accuracy-and-speed.md, "The globe's seams"); else infinity.
double horizonReach(const Heightfield& field, const HorizonOptions& options);

// The methods by name: reference, sweep, scan, seed. Throws InvalidInput for an unknown name,
// listing the known ones.
std::unique_ptr<HorizonMethod> makeHorizonMethod(std::string_view name);
std::vector<std::string> horizonMethodNames();
// The names of the exact methods (HorizonMethod::exact), in the order of horizonMethodNames.
std::vector<std::string> exactHorizonMethodNames();

// The ground truth: the horizon (radians) of sample (col, row) along `azimuth` (radians),
// marching the ray in steps of options.reference_step cells over bilinear heights.
double referenceHorizon(const Heightfield& field, int col, int row, double azimuth,
                        const HorizonOptions& options);

}  // namespace terralux
