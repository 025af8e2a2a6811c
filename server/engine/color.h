// Linear RGB triples for irradiance (W/m^2) and radiance (W/m^2/sr).
#pragma once

namespace terralux {

// Each channel is the broadband quantity of a white light that would look the same, so white
// light of E W/m^2 reads (E, E, E).
struct Rgb {
  float r = 0, g = 0, b = 0;

  Rgb& operator+=(const Rgb& o) {
    r += o.r;
    g += o.g;
    b += o.b;
    return *this;
  }
  friend Rgb operator+(Rgb lhs, const Rgb& rhs) { return lhs += rhs; }
  friend Rgb operator*(Rgb a, float s) { return {a.r * s, a.g * s, a.b * s}; }
  friend Rgb operator*(float s, Rgb a) { return a * s; }
  friend Rgb operator*(const Rgb& lhs, const Rgb& rhs) {
    return {lhs.r * rhs.r, lhs.g * rhs.g, lhs.b * rhs.b};
  }
  float operator[](int c) const { return c == 0 ? r : c == 1 ? g : b; }
  float& operator[](int c) { return c == 0 ? r : c == 1 ? g : b; }
};

}  // namespace terralux
