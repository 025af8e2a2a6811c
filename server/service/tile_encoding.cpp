#include "service/tile_encoding.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <half.h>

#include <cstring>
#include <vector>

#include "engine/lightmap.h"

namespace terralux::service {

std::uint16_t halfBits(float value) { return half(value).bits(); }

void encodeTile(std::span<const Rgb> values, int width, int height, TileEncoding encoding,
                double exposure, v1::LightmapTile& tile) {
  const std::size_t n = values.size();
  std::string& data = *tile.mutable_data();
  switch (encoding) {
    case TileEncoding::kSrgb8: {
      const auto bytes = encodeSrgb8(values, exposure);
      data.assign(reinterpret_cast<const char*>(bytes.data()), bytes.size());
      tile.set_encoding(v1::ENCODING_SRGB8);
      return;
    }
    case TileEncoding::kExr: {
      std::vector<half> px(n * 3);
      for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) px[i * 3 + c] = half(values[i][c]);
      Imf::Header header(width, height);
      header.compression() = Imf::ZIP_COMPRESSION;
      Imf::FrameBuffer fb;
      const char* names[3] = {"R", "G", "B"};
      for (int c = 0; c < 3; ++c) {
        header.channels().insert(names[c], Imf::Channel(Imf::HALF));
        fb.insert(names[c], Imf::Slice(Imf::HALF, reinterpret_cast<char*>(px.data() + c),
                                       sizeof(half) * 3, sizeof(half) * 3 * width));
      }
      Imf::StdOSStream stream;
      {
        Imf::OutputFile file(stream, header);
        file.setFrameBuffer(fb);
        file.writePixels(height);
      }
      data = stream.str();
      tile.set_encoding(v1::ENCODING_EXR);
      return;
    }
    case TileEncoding::kRgbFloat: {
      data.resize(n * 12);
      for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
          const float v = values[i][c];
          std::memcpy(&data[(i * 3 + c) * 4], &v, 4);  // little-endian hosts
        }
      tile.set_encoding(v1::ENCODING_RGB_FLOAT);
      return;
    }
    case TileEncoding::kRgbHalf: {
      data.resize(n * 6);
      for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
          const std::uint16_t bits = halfBits(values[i][c]);
          std::memcpy(&data[(i * 3 + c) * 2], &bits, 2);  // little-endian hosts
        }
      tile.set_encoding(v1::ENCODING_RGB_HALF);
      return;
    }
  }
}

}  // namespace terralux::service
