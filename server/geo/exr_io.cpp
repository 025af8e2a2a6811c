#include "geo/exr_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <half.h>

#include <cstdio>
#include <filesystem>
#include <vector>

#include "geo/raster_io.h"

namespace terralux::geo {

void writeExr(const std::string& path, int width, int height, std::span<const Rgb> pixels,
              ExrPixel type) {
  const std::string tmp = path + ".tmp";
  try {
    Imf::Header header(width, height);
    header.compression() = Imf::ZIP_COMPRESSION;
    const Imf::PixelType pt = type == ExrPixel::kHalf ? Imf::HALF : Imf::FLOAT;
    for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(pt));
    Imf::FrameBuffer fb;
    const std::size_t n = static_cast<std::size_t>(width) * height;
    std::vector<half> halves;
    std::vector<float> floats;
    if (type == ExrPixel::kHalf) {
      halves.resize(n * 3);
      for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) halves[i * 3 + c] = half(pixels[i][c]);
      for (int c = 0; c < 3; ++c)
        fb.insert(c == 0 ? "R" : c == 1 ? "G" : "B",
                  Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halves.data() + c),
                             sizeof(half) * 3, sizeof(half) * 3 * width));
    } else {
      floats.resize(n * 3);
      for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) floats[i * 3 + c] = pixels[i][c];
      for (int c = 0; c < 3; ++c)
        fb.insert(c == 0 ? "R" : c == 1 ? "G" : "B",
                  Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(floats.data() + c),
                             sizeof(float) * 3, sizeof(float) * 3 * width));
    }
    {
      Imf::OutputFile file(tmp.c_str(), header);
      file.setFrameBuffer(fb);
      file.writePixels(height);
    }
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    throw RasterError(path + ": cannot write EXR: " + e.what());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw RasterError(path + ": cannot move into place: " + ec.message());
}

}  // namespace terralux::geo
