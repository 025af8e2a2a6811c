#include "client.h"

#include <ImfRgbaFile.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/security/credentials.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

namespace terralux::client {

// Calls wait for the server to be reachable (a server just starting, a replica restarting)
// for up to the client's timeout (and never past its deadline) instead of failing at once;
// each is known to cancel() while it is in flight.
class Client::InFlight {
 public:
  InFlight(Client& client, grpc::ClientContext& ctx) : client_(client), ctx_(ctx) {
    ctx.set_wait_for_ready(true);
    std::lock_guard lock(client.mutex_);
    ctx.set_deadline(std::min(std::chrono::system_clock::now() + client.timeout_, client.deadline_));
    if (client.cancelled_) ctx.TryCancel();  // ends with CANCELLED as soon as it starts
    client.inFlight_.insert(&ctx);
    ++client.calls_;
  }
  ~InFlight() {
    std::lock_guard lock(client_.mutex_);
    client_.inFlight_.erase(&ctx_);
  }
  InFlight(const InFlight&) = delete;
  InFlight& operator=(const InFlight&) = delete;

 private:
  Client& client_;
  grpc::ClientContext& ctx_;
};

void Client::setDeadline(std::chrono::system_clock::time_point deadline) {
  std::lock_guard lock(mutex_);
  deadline_ = deadline;
}

void Client::cancel() {
  std::lock_guard lock(mutex_);
  cancelled_ = true;
  for (grpc::ClientContext* ctx : inFlight_) ctx->TryCancel();
}

bool Client::answering(std::chrono::milliseconds within) {
  if (channel_->GetState(true) == GRPC_CHANNEL_READY) return true;
  return channel_->WaitForConnected(std::chrono::system_clock::now() + within);
}

std::string Client::explain(const grpc::Status& s) {
  const auto code = s.error_code();
  if ((code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::DEADLINE_EXCEEDED) &&
      !answering(std::chrono::seconds(1)))
    return "the server at " + target_ + " stopped answering (" + s.error_message() + ")";
  return s.error_message();
}

Client::Client(const std::string& target, std::chrono::seconds timeout)
    : Client(target, Connection(), timeout) {}

Client::Client(const std::string& target, const Connection& connection,
               std::chrono::seconds timeout)
    : target_(target), connection_(connection), timeout_(timeout) {
  grpc::ChannelArguments args;
  // Spread calls over every address the target resolves to.
  // and let gRPC itself retry a call that never reached a server (every RPC is idempotent).
  args.SetServiceConfigJSON(R"({
    "loadBalancingConfig": [{"round_robin": {}}],
    "methodConfig": [{
      "name": [{"service": "terralux.v1.Terralux"}],
      "retryPolicy": {"maxAttempts": 3, "initialBackoff": "0.1s", "maxBackoff": "1s",
                      "backoffMultiplier": 2, "retryableStatusCodes": ["UNAVAILABLE"]}
    }]})");
  args.SetMaxReceiveMessageSize(64 << 20);
  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (connection.tls()) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = connection.caPem;
    ssl.pem_cert_chain = connection.certPem;
    ssl.pem_private_key = connection.keyPem;
    credentials = grpc::SslCredentials(ssl);
  }
  channel_ = grpc::CreateCustomChannel(target, credentials, args);
  stub_ = v1::Terralux::NewStub(channel_);
}

Client::Client(std::shared_ptr<grpc::Channel> channel, const Connection& connection,
               std::chrono::seconds timeout)
    : target_("in-process"), connection_(connection), timeout_(timeout),
      channel_(std::move(channel)), stub_(v1::Terralux::NewStub(channel_)) {}

void Client::connect() {
  const auto within = connection_.connectTimeout;
  auto until = std::chrono::system_clock::now() + within;
  {
    std::lock_guard lock(mutex_);
    until = std::min(until, deadline_);
  }
  if (channel_->WaitForConnected(until)) return;
  const std::string why = diagnose(target_, connection_.tls());
  throw std::runtime_error("cannot reach " + target_ + " within " +
                           std::to_string(within.count()) + " s" + (why.empty() ? "" : ": " + why));
}

grpc::Status Client::listTerrains(std::vector<v1::TerrainInfo>& out) {
  grpc::ClientContext ctx;
  const InFlight held(*this, ctx);
  v1::ListTerrainsResponse response;
  const grpc::Status s = stub_->ListTerrains(&ctx, v1::ListTerrainsRequest(), &response);
  out.assign(response.terrains().begin(), response.terrains().end());
  return s;
}

grpc::Status Client::getTerrain(const std::string& name, v1::TerrainInfo& out) {
  grpc::ClientContext ctx;
  const InFlight held(*this, ctx);
  v1::GetTerrainRequest request;
  request.set_terrain(name);
  return stub_->GetTerrain(&ctx, request, &out);
}

grpc::Status Client::getLightmap(const v1::GetLightmapRequest& request, v1::LightmapTile& out) {
  grpc::ClientContext ctx;
  const InFlight held(*this, ctx);
  return stub_->GetLightmap(&ctx, request, &out);
}

grpc::Status Client::streamLightmaps(const v1::StreamLightmapsRequest& request,
                                     const std::function<void(const v1::LightmapTile&)>& onTile) {
  grpc::ClientContext ctx;
  const InFlight held(*this, ctx);
  auto reader = stub_->StreamLightmaps(&ctx, request);
  v1::LightmapTile tile;
  while (reader->Read(&tile)) onTile(tile);
  return reader->Finish();
}

grpc::Status Client::streamHorizonTiles(
    const v1::StreamHorizonTilesRequest& request,
    const std::function<bool(const v1::HorizonTile&)>& onTile) {
  grpc::ClientContext ctx;
  const InFlight held(*this, ctx);
  auto reader = stub_->StreamHorizonTiles(&ctx, request);
  v1::HorizonTile tile;
  bool going = true;
  while (reader->Read(&tile))
    if (going && !onTile(tile)) {
      going = false;
      ctx.TryCancel();  // the server drops the queued work; Read ends soon
    }
  return reader->Finish();
}

grpc::Status Client::deformTerrain(const v1::DeformTerrainRequest& request,
                                   v1::TerrainChange& out, const std::string& token) {
  grpc::ClientContext ctx;
  const InFlight held(*this, ctx);
  const std::string& bearer = token.empty() ? connection_.token : token;
  if (!bearer.empty()) ctx.AddMetadata("authorization", "Bearer " + bearer);
  return stub_->DeformTerrain(&ctx, request, &out);
}

grpc::Status Client::watchTerrain(const v1::WatchTerrainRequest& request,
                                  const std::function<bool(const v1::TerrainChange&)>& onChange) {
  grpc::ClientContext ctx;
  const InFlight held(*this, ctx);
  auto reader = stub_->WatchTerrain(&ctx, request);
  v1::TerrainChange change;
  while (reader->Read(&change))
    if (!onChange(change)) {
      ctx.TryCancel();
      reader->Finish();
      return grpc::Status::OK;
    }
  return reader->Finish();
}

grpc::Status Client::getElevationTile(const v1::GetElevationTileRequest& request,
                                      v1::ElevationTile& out) {
  grpc::ClientContext ctx;
  const InFlight held(*this, ctx);
  return stub_->GetElevationTile(&ctx, request, &out);
}

grpc::Status Client::getHorizonTile(const v1::GetHorizonTileRequest& request,
                                    v1::HorizonTile& out) {
  grpc::ClientContext ctx;
  const InFlight held(*this, ctx);
  return stub_->GetHorizonTile(&ctx, request, &out);
}

grpc::Status Client::getSkyTable(const v1::GetSkyTableRequest& request, v1::SkyTable& out) {
  grpc::ClientContext ctx;
  const InFlight held(*this, ctx);
  return stub_->GetSkyTable(&ctx, request, &out);
}

grpc::Status Client::fetchRegion(const std::string& terrain, int level, int x0, int y0, int x1,
                                 int y1, const v1::LightingParameters& lighting, int parallel,
                                 int maxAttempts,
                                 const std::function<void(const v1::LightmapTile&)>& onTile,
                                 RegionStats* stats) {
  struct Job {
    int x, y, attempt;
  };
  std::mutex mutex;
  std::vector<Job> queue;  // guarded by mutex
  for (int y = y1; y >= y0; --y)
    for (int x = x1; x >= x0; --x) queue.push_back({x, y, 0});
  std::set<std::pair<int, int>> delivered;  // guarded by mutex
  const std::size_t total = queue.size();
  grpc::Status failure = grpc::Status::OK;  // guarded by mutex
  RegionStats local;
  std::atomic<int> inFlight{0};
  auto retryable = [](grpc::StatusCode c) {
    return c == grpc::StatusCode::UNAVAILABLE || c == grpc::StatusCode::DEADLINE_EXCEEDED ||
           c == grpc::StatusCode::RESOURCE_EXHAUSTED || c == grpc::StatusCode::ABORTED;
  };
  // The next job, or none: wait (others may still requeue a failed tile) or finish.
  enum class Next { kRun, kWait, kDone };
  auto next = [&](Job& job) {
    std::lock_guard lock(mutex);
    if (!failure.ok() || delivered.size() == total) return Next::kDone;
    if (queue.empty()) return inFlight.load() == 0 ? Next::kDone : Next::kWait;
    job = queue.back();
    queue.pop_back();
    ++inFlight;
    return Next::kRun;
  };
  auto worker = [&] {
    for (;;) {
      Job job;
      const Next n = next(job);
      if (n == Next::kDone) return;
      if (n == Next::kWait) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      if (job.attempt > 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(100 << std::min(job.attempt - 1, 4)));
      v1::GetLightmapRequest request;
      request.set_terrain(terrain);
      request.mutable_tile()->set_level(level);
      request.mutable_tile()->set_x(job.x);
      request.mutable_tile()->set_y(job.y);
      *request.mutable_lighting() = lighting;
      v1::LightmapTile tile;
      grpc::ClientContext ctx;
      const InFlight held(*this, ctx);
      const grpc::Status s = stub_->GetLightmap(&ctx, request, &tile);
      std::lock_guard lock(mutex);
      --inFlight;
      if (s.ok()) {
        if (delivered.insert({job.x, job.y}).second) {  // exactly once
          ++local.tiles;
          ++local.byReplica[tile.stats().replica()];
          onTile(tile);
        }
      } else if (retryable(s.error_code()) && job.attempt + 1 < maxAttempts) {
        ++local.retries;
        queue.push_back({job.x, job.y, job.attempt + 1});
      } else if (failure.ok()) {
        failure = s;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int i = 0; i < std::max(1, parallel); ++i) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (stats) *stats = local;
  return failure;
}

bool isRefusal(const grpc::Status& s) {
  switch (s.error_code()) {
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::NOT_FOUND:
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED:
    case grpc::StatusCode::FAILED_PRECONDITION:
      return true;
    default:
      return false;
  }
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
    : tileSize_(tileSize), x0_(x0), y0_(y0), x1_(x1) {
  width_ = std::min(levelWidth - x0 * tileSize, (x1 - x0 + 1) * tileSize + 1);
  height_ = std::min(levelHeight - y0 * tileSize, (y1 - y0 + 1) * tileSize + 1);
  rgb_.assign(static_cast<std::size_t>(width_) * height_ * 3, 0.0f);
  holder_.assign(static_cast<std::size_t>(width_) * height_, std::numeric_limits<int>::max());
}

void Mosaic::place(const v1::LightmapTile& tile) {
  const std::vector<float> px = decodeRgb(tile);
  const int ox = (tile.tile().x() - x0_) * tileSize_, oy = (tile.tile().y() - y0_) * tileSize_;
  const int rank = (tile.tile().y() - y0_) * (x1_ - x0_ + 1) + (tile.tile().x() - x0_);
  for (int r = 0; r < tile.height(); ++r)
    for (int c = 0; c < tile.width(); ++c) {
      const int x = ox + c, y = oy + r;
      if (x < 0 || y < 0 || x >= width_ || y >= height_) continue;
      int& holder = holder_[static_cast<std::size_t>(y) * width_ + x];
      if (rank > holder) continue;  // an earlier tile's shared edge
      holder = rank;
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
  try {
    {
      Imf::RgbaOutputFile file(tmp.c_str(), width, height, Imf::WRITE_RGB);
      file.setFrameBuffer(px.data(), 1, width);
      file.writePixels(height);
    }
    std::filesystem::rename(tmp, path);
  } catch (const std::exception& e) {
    // A full disk or a folder gone: no half-written file left behind, one line saying why.
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot write: " + e.what());
  }
}

std::unique_ptr<v1::Terralux::Stub> stubOnOwnChannel(const std::string& target, int channel) {
  grpc::ChannelArguments args;
  args.SetInt("terralux.own_channel", channel);  // a distinct argument: a distinct connection
  return v1::Terralux::NewStub(
      grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args));
}

}  // namespace terralux::client
