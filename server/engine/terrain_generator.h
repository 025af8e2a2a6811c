// The embedded demo terrain: a procedural, seeded, deterministic mountain range with sharp
// ridges and rounded valleys, so that terralux runs on a machine with no data.
#pragma once

#include <cstdint>

#include "engine/heightfield.h"

namespace terralux {

struct TerrainSpec {
  int width = 512, height = 512;  // samples
  double cell_size = 30;          // metres, both axes
  std::uint32_t seed = 1;
  double relief = 2200;           // metres between the lowest and highest point
  double feature_size = 10000;    // metres: wavelength of the largest ridges
};

// Ridged multifractal noise (Musgrave) over a domain-warped plane, valleys flattened by a
// power curve. The same spec gives the same heights on every run.
Heightfield generateTerrain(const TerrainSpec& spec);

}  // namespace terralux
