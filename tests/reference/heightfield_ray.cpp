#include "reference/heightfield_ray.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace terralux::reference {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// The four corners of cell (i, j) as z = z00 + bx fu + by fv + bxy fu fv, fu, fv in [0, 1].
struct Patch {
  double z00, bx, by, bxy;
  Patch(const Heightfield& f, int i, int j) {
    const double a = f.at(i, j), b = f.at(i + 1, j), c = f.at(i, j + 1), d = f.at(i + 1, j + 1);
    z00 = a;
    bx = b - a;
    by = c - a;
    bxy = a - b - c + d;
  }
  double at(double fu, double fv) const { return z00 + bx * fu + by * fv + bxy * fu * fv; }
};

// Smallest root of A s^2 + B s + C in (0, len], given C > 0; infinity when there is none.
double firstRoot(double A, double B, double C, double len) {
  double r1 = kInf, r2 = kInf;
  if (std::fabs(A) <= 1e-14 * (std::fabs(B) + std::fabs(C))) {
    if (B < 0) r1 = -C / B;
  } else {
    const double disc = B * B - 4 * A * C;
    if (disc < 0) return kInf;
    const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
    r1 = q / A;
    r2 = q != 0 ? C / q : kInf;
  }
  double best = kInf;
  for (double r : {r1, r2})
    if (r > 0 && r <= len) best = std::min(best, r);
  return best;
}
}  // namespace

HeightfieldRay::HeightfieldRay(const Heightfield& f) : field_(f) {
  if (f.width() < 2 || f.height() < 2)
    throw InvalidInput("path tracer: the heightfield needs at least 2 x 2 samples");
  cellMax_.resize(static_cast<std::size_t>(f.width() - 1) * (f.height() - 1));
  maxHeight_ = -kInf;
  for (int j = 0; j + 1 < f.height(); ++j)
    for (int i = 0; i + 1 < f.width(); ++i) {
      const float m = std::max({f.at(i, j), f.at(i + 1, j), f.at(i, j + 1), f.at(i + 1, j + 1)});
      cellMax_[static_cast<std::size_t>(j) * (f.width() - 1) + i] = m;
      maxHeight_ = std::max(maxHeight_, static_cast<double>(m));
    }
}

double HeightfieldRay::firstGridLine(const Point3& d) const {
  const double tu = d.x != 0 ? field_.dx() / std::fabs(d.x) : kInf;
  const double tv = d.y != 0 ? field_.dy() / std::fabs(d.y) : kInf;
  return std::min(tu, tv);
}

double HeightfieldRay::height(double x, double y) const {
  const double u = x / field_.dx(), v = -y / field_.dy();
  const int i = std::clamp(static_cast<int>(std::floor(u)), 0, field_.width() - 2);
  const int j = std::clamp(static_cast<int>(std::floor(v)), 0, field_.height() - 2);
  return Patch(field_, i, j).at(u - i, v - j);
}

Point3 HeightfieldRay::normal(double x, double y) const {
  const double u = x / field_.dx(), v = -y / field_.dy();
  const int i = std::clamp(static_cast<int>(std::floor(u)), 0, field_.width() - 2);
  const int j = std::clamp(static_cast<int>(std::floor(v)), 0, field_.height() - 2);
  const Patch p(field_, i, j);
  const double dzdx = (p.bx + p.bxy * (v - j)) / field_.dx();
  const double dzdy = -(p.by + p.bxy * (u - i)) / field_.dy();  // rows run south
  const double inv = 1 / std::sqrt(dzdx * dzdx + dzdy * dzdy + 1);
  return {-dzdx * inv, -dzdy * inv, inv};
}

RayHit HeightfieldRay::trace(const Point3& o, const Point3& d, double tMin) const {
  const int w = field_.width(), h = field_.height();
  const double du = d.x / field_.dx(), dv = -d.y / field_.dy();  // grid units per metre
  double t = tMin;
  double u = (o.x + t * d.x) / field_.dx(), v = -(o.y + t * d.y) / field_.dy();
  const double eps = 1e-9;
  if (u < -eps || v < -eps || u > w - 1 + eps || v > h - 1 + eps) return {};
  // The cell the ray is in (on a cell line, the one it moves into).
  int i = static_cast<int>(std::floor(u)), j = static_cast<int>(std::floor(v));
  if (du < 0 && u - i < eps) --i;
  if (dv < 0 && v - j < eps) --j;
  if (du >= 0 && i + 1 - u < eps && i + 1 <= w - 2) ++i;
  if (dv >= 0 && j + 1 - v < eps && j + 1 <= h - 2) ++j;
  i = std::clamp(i, 0, w - 2);
  j = std::clamp(j, 0, h - 2);
  const int stepU = du > 0 ? 1 : -1, stepV = dv > 0 ? 1 : -1;
  const double deltaU = du != 0 ? 1 / std::fabs(du) : kInf;
  const double deltaV = dv != 0 ? 1 / std::fabs(dv) : kInf;
  double nextU = du > 0 ? t + (i + 1 - u) / du : du < 0 ? t + (u - i) / -du : kInf;
  double nextV = dv > 0 ? t + (j + 1 - v) / dv : dv < 0 ? t + (v - j) / -dv : kInf;
  for (;;) {
    const double zStart = o.z + t * d.z;
    if (d.z >= 0 && zStart > maxHeight_) return {};  // above everything, rising
    const double tEnd = std::min(nextU, nextV);
    const double zEnd = d.z == 0 ? zStart : o.z + std::min(tEnd, 1e12) * d.z;
    const double zLow = std::min(zStart, zEnd);
    if (zLow <= cellMax_[static_cast<std::size_t>(j) * (w - 1) + i]) {
      const Patch p(field_, i, j);
      const double pu = (o.x + t * d.x) / field_.dx() - i, pv = -(o.y + t * d.y) / field_.dy() - j;
      const double C = zStart - p.at(pu, pv);
      double s = 0;
      if (C > 0) {
        const double A = -p.bxy * du * dv;
        const double B = d.z - (p.bx * du + p.by * dv + p.bxy * (pu * dv + pv * du));
        s = firstRoot(A, B, C, tEnd - t);
      }
      if (s < kInf) {
        const double th = t + s;
        RayHit hit;
        hit.hit = true;
        hit.position = {o.x + th * d.x, o.y + th * d.y, 0};
        hit.position.z = height(hit.position.x, hit.position.y);
        hit.normal = normal(hit.position.x, hit.position.y);
        return hit;
      }
    }
    if (nextU < nextV) {
      i += stepU;
      t = nextU;
      nextU += deltaU;
      if (i < 0 || i > w - 2) return {};
    } else {
      if (nextV == kInf) return {};  // vertical ray: one cell only
      j += stepV;
      t = nextV;
      nextV += deltaV;
      if (j < 0 || j > h - 2) return {};
    }
  }
}

}  // namespace terralux::reference
