// 8-bit RGB PNG files (libpng), written under a temporary name and renamed into place.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace terralux::render {

// rgb: width * height * 3 bytes, row 0 at the top. Throws std::runtime_error naming the file.
void writePngRgb(const std::string& path, int width, int height,
                 const std::vector<std::uint8_t>& rgb);

}  // namespace terralux::render
