#include "reference/path_tracer.h"

#include <cmath>

namespace terralux::reference {

namespace {
Point3 operator*(double s, const Point3& p) { return {s * p.x, s * p.y, s * p.z}; }
Point3 operator+(const Point3& a, const Point3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
double dot3(const Point3& a, const Point3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Point3 cross3(const Point3& a, const Point3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Point3 unit(const Point3& p) { return (1 / std::sqrt(dot3(p, p))) * p; }

// Two unit axes completing n (unit) to an orthonormal frame.
void frame(const Point3& n, Point3& u, Point3& v) {
  u = unit(cross3(std::fabs(n.x) < 0.9 ? Point3{1, 0, 0} : Point3{0, 1, 0}, n));
  v = cross3(n, u);
}

// Cosine-weighted direction about n from (a, b) in [0, 1)^2 (Malley: a disc lifted up).
Point3 cosineDirection(const Point3& n, double a, double b) {
  Point3 u, v;
  frame(n, u, v);
  const double r = std::sqrt(a), phi = 2 * kPi * b;
  return r * std::cos(phi) * u + r * std::sin(phi) * v + std::sqrt(std::max(0.0, 1 - a)) * n;
}

// Offset of a secondary ray's origin above the surface (metres): far below a cell, far above
// the rounding of heights of a few km.
constexpr double kLift = 1e-3;
}  // namespace

// splitmix64: a texel's own stream, independent of threads and of the other texels.
struct PathTracer::Rng {
  std::uint64_t state;
  Rng(std::uint32_t seed, int col, int row)
      : state((static_cast<std::uint64_t>(seed) << 42) ^
              (static_cast<std::uint64_t>(static_cast<std::uint32_t>(col)) << 21) ^
              static_cast<std::uint32_t>(row)) {}
  double operator()() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }
};

namespace {
SkyParams skyWithSun(const LightingParams& p) {
  SkyParams s = p.sky_params;
  s.sun_azimuth = p.sun_azimuth;
  s.sun_elevation = p.sun_elevation;
  return s;
}
int side(int samples, const char* what) {
  const int s = static_cast<int>(std::lround(std::sqrt(static_cast<double>(samples))));
  if (samples < 1 || s * s != samples)
    throw InvalidInput(std::string("path tracer: ") + what + " must be a square number >= 1");
  return s;
}
}  // namespace

PathTracer::PathTracer(const Heightfield& field, const LightingParams& lighting,
                       const PathTracerOptions& options)
    : field_(field), ray_(field), lighting_(lighting), options_(options),
      sky_(skyWithSun(lighting)), normals_(computeNormals(field)) {
  LightingParams check = lighting;
  check.albedo = {0, 0, 0};
  check.validate();
  for (int c = 0; c < 3; ++c)
    if (!(lighting.albedo[c] >= 0 && lighting.albedo[c] <= 1))
      throw InvalidInput("path tracer: albedo must be in [0, 1] per channel");
  side(options.sky_samples, "sky samples");
  side(options.sun_samples, "sun samples");
  if (options.bounces < 0) throw InvalidInput("path tracer: bounces must be >= 0");

  const Vec3 s = directionFromAngles(lighting.sun_azimuth, lighting.sun_elevation);
  sun_ = unit({s.x, s.y, s.z});
  frame(sun_, sunU_, sunV_);
  cosRadius_ = std::cos(lighting.sun_radius);
  if (lighting.sun) {
    const Rgb dni = directNormalIrradiance(lighting.sun_elevation, lighting.sky_params.turbidity);
    for (int c = 0; c < 3; ++c) dni_[c] = dni[c];
  }
  // Open flat ground: the sun's disc above the horizontal, and the sky integrated by the
  // midpoint rule (90 x 180 cells; the distant ground is a small part of any texel's light).
  const double visible = sunVisibleFraction(lighting.sun_elevation, 0, lighting.sun_radius);
  for (int c = 0; c < 3; ++c) open_[c] = dni_[c] * std::max(0.0, sun_.z) * visible;
  if (lighting.sky) {
    constexpr int kE = 90, kA = 180;
    const double de = kHalfPi / kE, da = 2 * kPi / kA;
    for (int j = 0; j < kE; ++j) {
      const double e = (j + 0.5) * de;
      for (int a = 0; a < kA; ++a) {
        const Rgb l = sky_.radiance((a + 0.5) * da, e);
        for (int c = 0; c < 3; ++c) open_[c] += l[c] * std::sin(e) * std::cos(e) * de * da;
      }
    }
  }
}

Rgb PathTracer::openGroundIrradiance() const {
  return {static_cast<float>(open_[0]), static_cast<float>(open_[1]),
          static_cast<float>(open_[2])};
}

// The direction of point (a, b) in [0, 1)^2 of the sun's disc, uniform over its solid angle:
// cos(theta) uniform in [cos r, 1].
Point3 PathTracer::sunDirection(double a, double b) const {
  const double cosT = 1 - a * (1 - cosRadius_), sinT = std::sqrt(1 - cosT * cosT);
  const double phi = 2 * kPi * b;
  return cosT * sun_ + sinT * std::cos(phi) * sunU_ + sinT * std::sin(phi) * sunV_;
}

// The sun through one point (a, b) of its disc: DNI max(0, n . w) when nothing hides it.
PathTracer::Sum PathTracer::sunPoint(const Point3& x, const Point3& n, double tMin, double a,
                                     double b) const {
  if (!lighting_.sun) return {0, 0, 0};
  const Point3 w = sunDirection(a, b);
  const double cosine = dot3(n, w);
  if (cosine <= 0) return {0, 0, 0};
  if (ray_.trace(x, w, tMin < 0 ? ray_.firstGridLine(w) : tMin).hit) return {0, 0, 0};
  return {dni_[0] * cosine, dni_[1] * cosine, dni_[2] * cosine};
}

// pi times the radiance arriving along d (unit), given what the ray met: the sky above the
// horizontal, distant open ground below it, or the terrain (albedo times its irradiance).
PathTracer::Sum PathTracer::skyOrGround(const Point3& d, const RayHit& hit, int bounces,
                                        Rng& rng) const {
  if (!hit.hit) {
    if (d.z > 0) {
      if (!lighting_.sky) return {0, 0, 0};
      const Rgb l = sky_.radiance(std::atan2(d.x, d.y), std::asin(std::min(d.z, 1.0)));
      return {kPi * l.r, kPi * l.g, kPi * l.b};
    }
    if (bounces < 1) return {0, 0, 0};
    return {lighting_.albedo.r * open_[0], lighting_.albedo.g * open_[1],
            lighting_.albedo.b * open_[2]};
  }
  if (bounces < 1) return {0, 0, 0};
  const Point3 y = hit.position + kLift * hit.normal;
  Sum e = sunPoint(y, hit.normal, 0, rng(), rng());
  const Sum more = gather(y, hit.normal, bounces - 1, rng);
  return {lighting_.albedo.r * (e[0] + more[0]), lighting_.albedo.g * (e[1] + more[1]),
          lighting_.albedo.b * (e[2] + more[2])};
}

// One cosine-weighted ray from a point of the terrain (not a receiver: no cell skipped).
PathTracer::Sum PathTracer::gather(const Point3& x, const Point3& n, int bounces,
                                   Rng& rng) const {
  const Point3 d = cosineDirection(n, rng(), rng());
  return skyOrGround(d, ray_.trace(x, d, 0), bounces, rng);
}

double PathTracer::sunVisibility(int col, int row) const {
  const Point3 x{col * field_.dx(), -row * field_.dy(), field_.at(col, row)};
  const int s = side(options_.sun_samples, "sun samples");
  Rng rng(options_.seed, col, row);
  int visible = 0;
  for (int i = 0; i < s; ++i)
    for (int j = 0; j < s; ++j) {
      const Point3 w = sunDirection((i + rng()) / s, (j + rng()) / s);
      visible += !ray_.trace(x, w, ray_.firstGridLine(w)).hit;
    }
  return static_cast<double>(visible) / (s * s);
}

Rgb PathTracer::irradiance(int col, int row) const {
  const Point3 x{col * field_.dx(), -row * field_.dy(), field_.at(col, row)};
  const Vec3 hn = normals_[field_.index(col, row)];
  const Point3 n = unit({hn.x, hn.y, hn.z});
  Rng rng(options_.seed, col, row);
  Sum sun{0, 0, 0}, sky{0, 0, 0};
  const int ss = side(options_.sun_samples, "sun samples");
  for (int i = 0; i < ss; ++i)
    for (int j = 0; j < ss; ++j) {
      const Sum e = sunPoint(x, n, -1, (i + rng()) / ss, (j + rng()) / ss);
      for (int c = 0; c < 3; ++c) sun[c] += e[c];
    }
  const int ks = side(options_.sky_samples, "sky samples");
  for (int i = 0; i < ks; ++i)
    for (int j = 0; j < ks; ++j) {
      const Point3 d = cosineDirection(n, (i + rng()) / ks, (j + rng()) / ks);
      const Sum e = skyOrGround(d, ray_.trace(x, d, ray_.firstGridLine(d)), options_.bounces, rng);
      for (int c = 0; c < 3; ++c) sky[c] += e[c];
    }
  Rgb out;
  for (int c = 0; c < 3; ++c)
    out[c] = static_cast<float>(sun[c] / (ss * ss) + sky[c] / (ks * ks));
  return out;
}

}  // namespace terralux::reference
