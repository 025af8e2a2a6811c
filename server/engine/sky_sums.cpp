#include "engine/sky_sums.h"

namespace terralux {

SkySums::SkySums(const SkySectorTable& table)
    : directions_(table.directions()),
      lanes_(static_cast<std::size_t>(directions_) * SkySectorTable::kEntries),
      blue_(lanes_.size()) {
  for (int k = 0; k < directions_; ++k) {
    const float s = table.sinAzimuth(k), c = table.cosAzimuth(k);
    for (int j = 0; j < SkySectorTable::kEntries; ++j) {
      const SkySectorTable::Entry& e = table.entry(k, j);
      const std::size_t i = static_cast<std::size_t>(k) * SkySectorTable::kEntries + j;
      lanes_[i] = Lanes{s * e[0], s * e[1], s * e[2], c * e[0], c * e[1], c * e[2], e[3], e[4]};
      blue_[i] = e[5];
    }
  }
}

}  // namespace terralux
