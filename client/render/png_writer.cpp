#include "png_writer.h"

#include <png.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace terralux::render {

void writePngRgb(const std::string& path, int width, int height,
                 const std::vector<std::uint8_t>& rgb) {
  if (rgb.size() != static_cast<std::size_t>(width) * height * 3)
    throw std::runtime_error(path + ": image size does not match its pixels");
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = PNG_FORMAT_RGB;
  const std::string tmp = path + ".tmp";
  if (!png_image_write_to_file(&image, tmp.c_str(), 0, rgb.data(), width * 3, nullptr)) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot write PNG: " + image.message);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot move into place: " + ec.message());
  }
}

}  // namespace terralux::render
