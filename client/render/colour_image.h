// Colour from an image the user gives: an orthophoto or any GDAL raster covering the
// terrain (RGB bands, or one band as grey), sampled at each tile sample's position.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "terralux/v1/terralux.pb.h"
#include "tile_data.h"

namespace terralux::render {

class ColourImage {
 public:
  // Reads the image (decimated to at most maxSide pixels a side) and prepares the mapping
  // from the terrain's grid to the image. With both CRSs known and different, positions are
  // transformed; an image without a CRS is taken to share the terrain's coordinates.
  // Throws std::runtime_error naming the file and the problem.
  ColourImage(const std::string& path, const v1::TerrainInfo& terrain, int maxSide = 8192);
  ~ColourImage();
  // sRGB RGB8 per tile sample (bilinear in the image); outside the image: mid grey.
  std::vector<std::uint8_t> colourFor(const TileData& tile) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terralux::render
