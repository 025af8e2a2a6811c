#include "client.h"

#include <ImfRgbaFile.h>
#include <grpcpp/grpcpp.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace terralux::client {

namespace {
// Calls wait for the server to be reachable (a server just starting, a replica restarting)
// for up to the client's timeout instead of failing at once.
void prepare(grpc::ClientContext& ctx, std::chrono::seconds timeout) {
  ctx.set_wait_for_ready(true);
  ctx.set_deadline(std::chrono::system_clock::now() + timeout);
}
}  // namespace

Client::Client(const std::string& target, std::chrono::seconds timeout) : timeout_(timeout) {
  grpc::ChannelArguments args;
  // Spread calls over every address the target resolves to.
  args.SetLoadBalancingPolicyName("round_robin");
  args.SetMaxReceiveMessageSize(64 << 20);
  channel_ = grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args);
  stub_ = v1::Terralux::NewStub(channel_);
}

grpc::Status Client::listTerrains(std::vector<v1::TerrainInfo>& out) {
  grpc::ClientContext ctx;
  prepare(ctx, timeout_);
  v1::ListTerrainsResponse response;
  const grpc::Status s = stub_->ListTerrains(&ctx, v1::ListTerrainsRequest(), &response);
  out.assign(response.terrains().begin(), response.terrains().end());
  return s;
}

grpc::Status Client::getTerrain(const std::string& name, v1::TerrainInfo& out) {
  grpc::ClientContext ctx;
  prepare(ctx, timeout_);
  v1::GetTerrainRequest request;
  request.set_terrain(name);
  return stub_->GetTerrain(&ctx, request, &out);
}

grpc::Status Client::getLightmap(const v1::GetLightmapRequest& request, v1::LightmapTile& out) {
  grpc::ClientContext ctx;
  prepare(ctx, timeout_);
  return stub_->GetLightmap(&ctx, request, &out);
}

grpc::Status Client::streamLightmaps(const v1::StreamLightmapsRequest& request,
                                     const std::function<void(const v1::LightmapTile&)>& onTile) {
  grpc::ClientContext ctx;
  prepare(ctx, timeout_);
  auto reader = stub_->StreamLightmaps(&ctx, request);
  v1::LightmapTile tile;
  while (reader->Read(&tile)) onTile(tile);
  return reader->Finish();
}

grpc::Status Client::getElevationTile(const v1::GetElevationTileRequest& request,
                                      v1::ElevationTile& out) {
  grpc::ClientContext ctx;
  prepare(ctx, timeout_);
  return stub_->GetElevationTile(&ctx, request, &out);
}

grpc::Status Client::getHorizonTile(const v1::GetHorizonTileRequest& request,
                                    v1::HorizonTile& out) {
  grpc::ClientContext ctx;
  prepare(ctx, timeout_);
  return stub_->GetHorizonTile(&ctx, request, &out);
}

std::vector<float> decodeRgb(const v1::LightmapTile& tile) {
  const std::size_t n = static_cast<std::size_t>(tile.width()) * tile.height() * 3;
  if (tile.encoding() == v1::ENCODING_RGB_FLOAT) {
    if (tile.data().size() != n * 4) throw std::runtime_error("tile data has the wrong size");
    std::vector<float> out(n);
    std::memcpy(out.data(), tile.data().data(), n * 4);
    return out;
  }
  if (tile.encoding() != v1::ENCODING_RGB_HALF)
    throw std::runtime_error("tile is neither RGB half nor RGB float");
  if (tile.data().size() != n * 2) throw std::runtime_error("tile data has the wrong size");
  std::vector<float> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    half h;
    std::uint16_t bits;
    std::memcpy(&bits, tile.data().data() + 2 * i, 2);
    h.setBits(bits);
    out[i] = h;
  }
  return out;
}

Mosaic::Mosaic(int tileSize, int x0, int y0, int x1, int y1, int levelWidth, int levelHeight)
    : tileSize_(tileSize), x0_(x0), y0_(y0) {
  width_ = std::min(levelWidth - x0 * tileSize, (x1 - x0 + 1) * tileSize + 1);
  height_ = std::min(levelHeight - y0 * tileSize, (y1 - y0 + 1) * tileSize + 1);
  rgb_.assign(static_cast<std::size_t>(width_) * height_ * 3, 0.0f);
}

void Mosaic::place(const v1::LightmapTile& tile) {
  const std::vector<float> px = decodeRgb(tile);
  const int ox = (tile.tile().x() - x0_) * tileSize_, oy = (tile.tile().y() - y0_) * tileSize_;
  for (int r = 0; r < tile.height(); ++r)
    for (int c = 0; c < tile.width(); ++c) {
      const int x = ox + c, y = oy + r;
      if (x < 0 || y < 0 || x >= width_ || y >= height_) continue;
      for (int ch = 0; ch < 3; ++ch)
        rgb_[(static_cast<std::size_t>(y) * width_ + x) * 3 + ch] =
            px[(static_cast<std::size_t>(r) * tile.width() + c) * 3 + ch];
    }
  ++placed_;
}

void writeExr(const std::string& path, int width, int height, const std::vector<float>& rgb) {
  std::vector<Imf::Rgba> px(static_cast<std::size_t>(width) * height);
  for (std::size_t i = 0; i < px.size(); ++i)
    px[i] = Imf::Rgba(rgb[i * 3], rgb[i * 3 + 1], rgb[i * 3 + 2], 1.0f);
  const std::string tmp = path + ".tmp";
  {
    Imf::RgbaOutputFile file(tmp.c_str(), width, height, Imf::WRITE_RGB);
    file.setFrameBuffer(px.data(), 1, width);
    file.writePixels(height);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace terralux::client
