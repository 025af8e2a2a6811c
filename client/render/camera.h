// Column-major 4x4 matrices (OpenGL's layout) and the cameras terralux-view uses.
#pragma once

#include <array>
#include <cmath>

namespace terralux::render {

using Mat4 = std::array<float, 16>;  // m[col * 4 + row]

inline Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int row = 0; row < 4; ++row) {
      float s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + row] * b[c * 4 + k];
      r[c * 4 + row] = s;
    }
  return r;
}

inline Mat4 translation(double x, double y, double z) {
  return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, float(x), float(y), float(z), 1};
}

inline Mat4 orthographic(double l, double r, double b, double t, double n, double f) {
  return {float(2 / (r - l)), 0, 0, 0, 0, float(2 / (t - b)), 0, 0, 0, 0, float(-2 / (f - n)), 0,
          float(-(r + l) / (r - l)), float(-(t + b) / (t - b)), float(-(f + n) / (f - n)), 1};
}

inline Mat4 perspective(double fovyRad, double aspect, double n, double f) {
  const double k = 1 / std::tan(fovyRad / 2);
  return {float(k / aspect), 0, 0, 0, 0, float(k), 0, 0, 0, 0, float((f + n) / (n - f)), -1,
          0, 0, float(2 * f * n / (n - f)), 0};
}

// A fly camera at (x, y, z) looking along yaw (clockwise from north, radians) and pitch
// (above the horizontal, radians). World: x east, y north, z up.
struct FlyCamera {
  double x = 0, y = 0, z = 0, yaw = 0, pitch = -0.5;
  double fovy = 0.9;  // radians
  void forward(double& fx, double& fy, double& fz) const {
    fx = std::sin(yaw) * std::cos(pitch);
    fy = std::cos(yaw) * std::cos(pitch);
    fz = std::sin(pitch);
  }
  // World to camera, relative to a world origin (ox, oy): keeps float precision near the eye.
  Mat4 view(double ox = 0, double oy = 0) const {
    double fx, fy, fz;
    forward(fx, fy, fz);
    // right = forward x up(0,0,1); up' = right x forward
    double rx = fy, ry = -fx, rz = 0;
    const double rn = std::hypot(rx, ry);
    rx /= rn;
    ry /= rn;
    const double ux = ry * fz - rz * fy, uy = rz * fx - rx * fz, uz = rx * fy - ry * fx;
    const double ex = x - ox, ey = y - oy, ez = z;
    return {float(rx), float(ux), float(-fx), 0, float(ry), float(uy), float(-fy), 0,
            float(rz), float(uz), float(-fz), 0,
            float(-(rx * ex + ry * ey + rz * ez)), float(-(ux * ex + uy * ey + uz * ez)),
            float(fx * ex + fy * ey + fz * ez), 1};
  }
};

}  // namespace terralux::render
