#include "engine/sky_sums.h"

namespace terralux {

SkySums::SkySums(const SkySectorTable& table)
    : directions_(table.directions()),
      entries_(static_cast<std::size_t>(directions_) * kStride) {
  for (int k = 0; k < directions_; ++k) {
    const float s = table.sinAzimuth(k), c = table.cosAzimuth(k);
    for (int j = 0; j < SkySectorTable::kEntries; ++j) {
      const SkySectorTable::Entry& e = table.entry(k, j);
      const std::size_t i = static_cast<std::size_t>(k) * kStride + j;
      entries_[i].lanes = Lanes{s * e[0], s * e[1], s * e[2], c * e[0], c * e[1], c * e[2], e[3], e[4],
                        e[5], 0, 0, 0, 0, 0, 0, 0};
    }
  }
}

template <int kD>
[[gnu::always_inline]] inline void SkySums::addRowOf(const Vec3* normals,
                                                     const std::uint16_t* index,
                                                     const std::uint8_t* voids, int n,
                                                     Rgb* out) const {
  const std::size_t d = static_cast<std::size_t>(kD > 0 ? kD : directions_);
  for (int x = 0; x < n; ++x)
    if (!voids[x]) out[x] += irradiance<kD>(normals[x], index + x * d);
}

// The usual direction counts get their sector loop unrolled. An AVX-512 copy besides AVX2:
// a look-up is one 16-lane addition there. (Its multiply-adds may be fused: the sums differ
// from the other copies' by float rounding only, well inside relight_match.h's bound.)
TERRALUX_AVX512_CLONES
void SkySums::addRow(const Vec3* normals, const std::uint16_t* index, const std::uint8_t* voids,
                     int n, Rgb* out) const {
  switch (directions_) {
    case 16: return addRowOf<16>(normals, index, voids, n, out);
    case 8: return addRowOf<8>(normals, index, voids, n, out);
    default: return addRowOf<0>(normals, index, voids, n, out);
  }
}

}  // namespace terralux
