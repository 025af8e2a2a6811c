// A synthetic globe for the antimeridian tests: 0.1 degree cells, 3600 x 1800 (longitudes
// -180 to 180, latitudes 90 to -90), sea level but for mountains straddling the antimeridian
// (and one near the north pole, where a cell's east-west size tends to zero).
#pragma once

#include <cmath>
#include <vector>

namespace terralux::test {

inline constexpr int kGlobeWidth = 3600, kGlobeHeight = 1800;

// Height (metres) of column col, row row of the globe turned `shift` columns west: the
// sample at col is the unturned globe's at col + shift (mod width). shift 1800 puts the
// antimeridian's mountains on the central meridian.
inline float globeHeight(int col, int row, int shift = 0) {
  const int c = (col + shift) % kGlobeWidth;
  const double lon = -180 + 0.1 * (c + 0.5), lat = 90 - 0.1 * (row + 0.5);
  struct Peak {
    double lon, lat, height, radius;  // degrees, degrees, metres, degrees of latitude
  };
  static constexpr Peak peaks[] = {{179.7, 10, 4000, 0.6},  {-179.6, 10.4, 3000, 0.5},
                                   {-179.9, -35, 2500, 0.8}, {179.95, 60, 3500, 0.4},
                                   {-179.5, 61, 2000, 0.7},  {179.0, 89.6, 2500, 0.2}};
  double z = 0;
  for (const Peak& p : peaks) {
    if (std::fabs(lat - p.lat) > 5 * p.radius) continue;  // exp(-25): nothing
    const double dlon = std::remainder(lon - p.lon, 360.0) * std::cos(p.lat * M_PI / 180);
    const double d2 = (dlon * dlon + (lat - p.lat) * (lat - p.lat)) / (p.radius * p.radius);
    z += p.height * std::exp(-d2);
  }
  return static_cast<float>(z);
}

inline std::vector<float> globeHeights(int shift = 0) {
  std::vector<float> v(static_cast<std::size_t>(kGlobeWidth) * kGlobeHeight);
  for (int r = 0; r < kGlobeHeight; ++r)
    for (int c = 0; c < kGlobeWidth; ++c)
      v[static_cast<std::size_t>(r) * kGlobeWidth + c] = globeHeight(c, r, shift);
  return v;
}

}  // namespace terralux::test
