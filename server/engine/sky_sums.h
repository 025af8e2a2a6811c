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
// nine products sin(phi_k) F, cos(phi_k) F and G in one 64-byte vector (seven zero lanes):
// a texel costs D additions of one 16-lane vector (one AVX-512 or two AVX2 additions, each
// with its look-up's address in one shift), and the normal is applied once at the end. The
// table is 1 MB at 16 directions; by experiment (every sector reading
// one 64 KB table instead) that costs about a tenth of the relight, the instructions the
// rest. Same values as SkySectorTable::irradiance but for float rounding (sky_sums_test.cpp).
class SkySums {
 public:
  // Lanes: sin F (r, g, b), cos F (r, g, b), G (r, g, b), then zeros.
  typedef float Lanes __attribute__((vector_size(64)));
  // A vector type's alignment follows the instruction set it is compiled for (16 bytes
  // without AVX), but the AVX-512 clone may load it with aligned moves: alignas fixes it.
  struct alignas(64) Entry {
    Lanes lanes;
  };

  explicit SkySums(const SkySectorTable& table);

  int directions() const { return directions_; }
  // Adds the irradiance to out[x] for the n texels of a row, given their normals and D table
  // indices each ([x * D + k]); texels with voids[x] != 0 are left as they are.
  void addRow(const Vec3* normals, const std::uint16_t* index, const std::uint8_t* voids, int n,
              Rgb* out) const;
  // Irradiance (W/m^2 per channel, >= 0) for a unit normal and its D table indices
  // (SkySectorTable::horizonIndex of each effective horizon). kD: D known when compiled (the
  // loop unrolled), or 0 for any.
  template <int kD = 0>
  [[gnu::always_inline]] Rgb irradiance(const Vec3& n, const std::uint16_t* index) const {
    constexpr std::size_t kE = kStride;
    const int d = kD > 0 ? kD : directions_;
    const Entry* entries = entries_.data();
    auto lanes = [&](std::size_t j) -> const Lanes& { return entries[j].lanes; };
    Lanes s;
    if constexpr (kD > 0 && (kD & (kD - 1)) == 0) {
      // A tree of additions (depth log2 D): one chain of D additions per texel would make
      // each texel wait on its own look-ups one after the other, longer than the
      // out-of-order window can cover with the next texels' work.
      Lanes v[kD];
      for (int k = 0; k < kD; ++k) v[k] = lanes(k * kE + index[k]);
      for (int half = kD / 2; half >= 1; half /= 2)
        for (int k = 0; k < half; ++k) v[k] += v[k + half];
      s = v[0];
    } else {
      Lanes even = {}, odd = {};  // two chains, each waiting on the other half as often
      int k = 0;
      for (; k + 1 < d; k += 2) {
        even += lanes(k * kE + index[k]);
        odd += lanes((k + 1) * kE + index[k + 1]);
      }
      if (k < d) even += lanes(k * kE + index[k]);
      s = even + odd;
    }
    // The normal applied in the lanes: (t0 + t3) + t6 per channel, t = s * (nx nx nx ny ..).
    // (__builtin_shufflevector, not GCC's __builtin_shuffle: clang builds the fuzz targets.)
    const Lanes t = s * Lanes{n.x, n.x, n.x, n.y, n.y, n.y, n.z, n.z, n.z};
    const Lanes u = t +
                    __builtin_shufflevector(t, t, 3, 4, 5, 3, 4, 5, 3, 4, 5, 3, 4, 5, 3, 4, 5, 3) +
                    __builtin_shufflevector(t, t, 6, 7, 8, 6, 7, 8, 6, 7, 8, 6, 7, 8, 6, 7, 8, 6);
    const Lanes zero = {};
    const Lanes e = u < zero ? zero : u;  // std::max(u, 0) lane by lane
    return {e[0], e[1], e[2]};
  }

 private:
  template <int kD>
  void addRowOf(const Vec3* normals, const std::uint16_t* index, const std::uint8_t* voids,
                int n, Rgb* out) const;

  int directions_;
  // Sector k's entries start at k * kStride: one entry more than kEntries, so that entry j
  // of the D sectors falls in D different cache sets (at a stride of 2^16 bytes they would
  // all share one set of the L1 and L2 caches, and a texel whose sectors have like horizons,
  // as on flat ground, would evict its own look-ups).
  static constexpr std::size_t kStride = SkySectorTable::kEntries + 1;
  std::vector<Entry> entries_;  // [k * kStride + j]
};

}  // namespace terralux
