// A Monte Carlo reference renderer over the bilinear heightfield: the truth the engine's
// lightmaps are scored against (bench/speed_accuracy.cpp) after it has been checked against
// closed forms (tests/reference/path_tracer_test.cpp). A reference, kept out of the service.
//
// It computes what a lightmap texel holds (engine/lightmap.h: linear RGB irradiance, W/m^2 per
// channel, on the surface at sample (col, row) with the engine's Horn normal) from the same
// LightingParams, by other means than the engine's:
// - the sun as its real disc of angular radius sun_radius (points sampled uniformly over the
//   disc's solid angle, each a shadow ray: soft shadows), of the engine's direct normal
//   irradiance directNormalIrradiance(sun_elevation, turbidity), times max(0, n . w) per point;
// - the engine's own sky radiance (engine/sky.h Sky::radiance: uniform, CIE overcast or
//   Preetham clear) for cosine-weighted rays that escape above the horizontal;
// - Lambertian interreflection with the albedo: a ray that meets the terrain brings
//   albedo / pi times the irradiance there, estimated by the same means (one sun point and one
//   further ray), to `bounces` reflections.
// Conventions as docs/design.md: x east, y north, z up, azimuth clockwise from the grid's north;
// the receiver sees terrain from the first grid line its ray crosses (its own cell stands for
// its tangent plane); the sky ends at the horizontal, and a ray that leaves the grid below it
// sees distant open flat ground (lit by the sun and the whole sky, no further bounce). No earth
// curvature (a grid in metres).
#pragma once

#include <array>
#include <cstdint>

#include "engine/lightmap.h"
#include "reference/heightfield_ray.h"

namespace terralux::reference {

struct PathTracerOptions {
  int sky_samples = 1024;  // cosine-weighted rays per texel, stratified (a square number)
  int sun_samples = 64;    // points on the sun's disc per texel, stratified (a square number)
  int bounces = 2;         // terrain reflections followed, >= 0 (0: direct light only)
  std::uint32_t seed = 1;  // a texel's samples depend on (seed, col, row) only
};

class PathTracer {
 public:
  // Keeps references to the field; validates the lighting (LightingParams::validate) and the
  // options (InvalidInput). The albedo may be up to 1 here (a white furnace for the tests).
  PathTracer(const Heightfield& field, const LightingParams& lighting,
             const PathTracerOptions& options);

  // Irradiance (W/m^2 per channel) at sample (col, row) with the engine's Horn normal.
  Rgb irradiance(int col, int row) const;
  // Fraction of the sun's disc (by solid angle) that no terrain hides from sample (col, row),
  // in [0, 1], sampled with sun_samples stratified points.
  double sunVisibility(int col, int row) const;
  // Irradiance of open flat ground (the distant ground a ray below the horizontal sees).
  Rgb openGroundIrradiance() const;

 private:
  using Sum = std::array<double, 3>;
  struct Rng;
  Point3 sunDirection(double a, double b) const;
  // tMin < 0: a receiver (terrain seen from its first grid line on).
  Sum sunPoint(const Point3& x, const Point3& n, double tMin, double a, double b) const;
  Sum skyOrGround(const Point3& d, const RayHit& hit, int bounces, Rng& rng) const;
  Sum gather(const Point3& x, const Point3& n, int bounces, Rng& rng) const;

  const Heightfield& field_;
  HeightfieldRay ray_;
  LightingParams lighting_;
  PathTracerOptions options_;
  Sky sky_;
  BigVector<Vec3> normals_;
  Sum dni_{}, open_{};
  Point3 sun_, sunU_, sunV_;  // the sun's centre and two axes across its disc
  double cosRadius_ = 1;
};

}  // namespace terralux::reference
