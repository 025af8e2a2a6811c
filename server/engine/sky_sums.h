// The sky sector table rearranged for relighting many texels at once: a_k factored out of the
// Stewart-Langer sum, so that a texel costs one addition per sector instead of a weighting.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/color.h"
#include "engine/math.h"
#include "engine/sky.h"

namespace terralux {

// With a_k = n_x sin(phi_k) + n_y cos(phi_k), the sector sum E = sum_k a_k F_k + n_z G_k is
//   E = n_x sum_k sin(phi_k) F_k + n_y sum_k cos(phi_k) F_k + n_z sum_k G_k,
// so the table holds, per sector k and entry j (SkySectorTable's entries and indices), the
// three products sin(phi_k) F, cos(phi_k) F and G. The per-texel work is D additions of one
// 8-lane vector (and one blue G); the normal is applied once at the end. Same values as
// SkySectorTable::irradiance but for float rounding (relative 1e-6, relight_test.cpp).
class SkySums {
 public:
  // Lanes: sin F (r, g, b), cos F (r, g, b), G (r, g); G's blue is kept apart (blue_).
  typedef float Lanes __attribute__((vector_size(32)));

  explicit SkySums(const SkySectorTable& table);

  int directions() const { return directions_; }
  // Irradiance (W/m^2 per channel, >= 0) for a unit normal and its D table indices
  // (SkySectorTable::horizonIndex of each effective horizon). kD: D known when compiled (the
  // loop unrolled), or 0 for any.
  template <int kD = 0>
  [[gnu::always_inline]] Rgb irradiance(const Vec3& n, const std::uint16_t* index) const {
    constexpr std::size_t kE = SkySectorTable::kEntries;
    const int d = kD > 0 ? kD : directions_;
    // Two chains of additions, so that each waits on the one before it half as often.
    Lanes even = {0, 0, 0, 0, 0, 0, 0, 0}, odd = even;
    float blueEven = 0, blueOdd = 0;
    const Lanes* lanes = lanes_.data();
    const float* blue = blue_.data();
    int k = 0;
    for (; k + 1 < d; k += 2) {
      const std::size_t j0 = k * kE + index[k], j1 = (k + 1) * kE + index[k + 1];
      even += lanes[j0];
      odd += lanes[j1];
      blueEven += blue[j0];
      blueOdd += blue[j1];
    }
    if (k < d) {
      const std::size_t j = k * kE + index[k];
      even += lanes[j];
      blueEven += blue[j];
    }
    const Lanes s = even + odd;
    const float gb = blueEven + blueOdd;
    return {std::max(n.x * s[0] + n.y * s[3] + n.z * s[6], 0.0f),
            std::max(n.x * s[1] + n.y * s[4] + n.z * s[7], 0.0f),
            std::max(n.x * s[2] + n.y * s[5] + n.z * gb, 0.0f)};
  }

 private:
  int directions_;
  std::vector<Lanes> lanes_;  // [k * kEntries + j]
  std::vector<float> blue_;   // G's blue, [k * kEntries + j]
};

}  // namespace terralux
