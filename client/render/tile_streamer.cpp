#include "tile_streamer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

namespace terralux::render {

namespace {
// A failed call, with its status so that a refusal is told from a passing failure.
struct CallFailed : std::runtime_error {
  CallFailed(const char* rpc, const grpc::Status& s)
      : std::runtime_error(std::string(rpc) + ": " + s.error_message()), status(s) {}
  grpc::Status status;
};
}  // namespace

void tilePlacement(const v1::TerrainInfo& t, const TileKey& key, double& originX,
                   double& originY, double& dx, double& dy) {
  dx = t.cell_size_x() * (1 << key.level);
  dy = t.cell_size_y() * (1 << key.level);
  originX = key.x * t.tile_size() * dx;
  originY = -key.y * t.tile_size() * dy;
}

TileStreamer::TileStreamer(const std::string& target, const client::Connection& connection,
                           const v1::TerrainInfo& terrain, Source source,
                           std::chrono::seconds callTimeout, const v1::VoidFill& voidFill)
    : client_(target, connection, callTimeout), terrain_(terrain), source_(source),
      voidFill_(voidFill) {
  thread_ = std::thread([this] { run(); });
}

TileStreamer::~TileStreamer() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  client_.cancel();  // a call waiting on a server that has gone ends now, not at its deadline
  thread_.join();
}

void TileStreamer::want(const std::vector<TileKey>& tiles) {
  {
    std::lock_guard lock(mutex_);
    wanted_ = tiles;
  }
  wake_.notify_all();
}

void TileStreamer::setLighting(const v1::LightingParameters& lighting) {
  {
    std::lock_guard lock(mutex_);
    lighting_ = lighting;
    lighting_.set_encoding(v1::ENCODING_RGB_FLOAT);
    ++version_;
  }
  wake_.notify_all();
}

std::vector<TileData> TileStreamer::takeReady() {
  std::lock_guard lock(mutex_);
  std::vector<TileData> out;
  out.swap(ready_);
  return out;
}

bool TileStreamer::settled() const {
  std::lock_guard lock(mutex_);
  if (!ready_.empty()) return false;
  for (const TileKey& k : wanted_) {
    auto it = delivered_.find(k);
    if (it == delivered_.end()) return false;
    if (source_ == Source::kLightmaps && it->second != version_.load()) return false;
  }
  return true;
}

std::string TileStreamer::lastError() const {
  std::lock_guard lock(mutex_);
  return error_;
}

std::string TileStreamer::refusal() const {
  std::lock_guard lock(mutex_);
  return refusedVersion_ == version_.load() ? refusal_ : std::string();
}

void TileStreamer::fetchHeights(const v1::TileId& id, TileData& d) {
  v1::GetElevationTileRequest er;
  er.set_terrain(terrain_.name());
  *er.mutable_tile() = id;
  *er.mutable_void_fill() = voidFill_;
  v1::ElevationTile e;
  const grpc::Status s = client_.getElevationTile(er, e);
  if (!s.ok()) throw CallFailed("GetElevationTile", s);
  d.width = e.width();
  d.height = e.height();
  d.heights.assign(e.heights().begin(), e.heights().end());
  d.voids.assign(e.void_mask().begin(), e.void_mask().end());
}

TileData TileStreamer::fetch(const TileKey& key, bool withHeights,
                             const v1::LightingParameters& lighting, std::uint64_t version) {
  TileData d;
  d.key = key;
  tilePlacement(terrain_, key, d.origin_x, d.origin_y, d.dx, d.dy);
  v1::TileId id;
  id.set_level(key.level);
  id.set_x(key.x);
  id.set_y(key.y);
  if (withHeights) fetchHeights(id, d);
  d.lighting = version;
  v1::GetLightmapRequest lr;
  lr.set_terrain(terrain_.name());
  *lr.mutable_tile() = id;
  *lr.mutable_lighting() = lighting;
  *lr.mutable_lighting()->mutable_void_fill() = voidFill_;
  v1::LightmapTile tile;
  const grpc::Status s = client_.getLightmap(lr, tile);
  if (!s.ok()) throw CallFailed("GetLightmap", s);
  d.lightmap = client::decodeRgb(tile);
  d.width = tile.width();
  d.height = tile.height();
  return d;
}

void TileStreamer::fetchHorizons(const std::vector<TileKey>& keys, std::uint64_t version) {
  v1::StreamHorizonTilesRequest req;
  req.set_terrain(terrain_.name());
  req.set_half_float(true);  // 2 bytes a direction and sample, as the GPU keeps them
  req.set_with_elevation(true);
  *req.mutable_void_fill() = voidFill_;
  for (const TileKey& k : keys) {
    v1::TileId* id = req.add_tiles();
    id->set_level(k.level);
    id->set_x(k.x);
    id->set_y(k.y);
  }
  const std::set<TileKey> asked(keys.begin(), keys.end());
  const grpc::Status s = client_.streamHorizonTiles(req, [&](const v1::HorizonTile& h) {
    TileData d;
    d.key = {h.tile().level(), h.tile().x(), h.tile().y()};
    const std::size_t n = static_cast<std::size_t>(h.width()) * h.height();
    // A reply that is not what was asked or not whole is dropped (and asked for again).
    if (!asked.count(d.key) || n == 0 || h.elevation().width() != h.width() ||
        h.elevation().height() != h.height() ||
        static_cast<std::size_t>(h.elevation().heights_size()) != n ||
        h.angles().size() != n * h.directions() * 2 || h.normals().size() != n * 12)
      return true;
    tilePlacement(terrain_, d.key, d.origin_x, d.origin_y, d.dx, d.dy);
    d.width = h.width();
    d.height = h.height();
    d.heights.assign(h.elevation().heights().begin(), h.elevation().heights().end());
    if (h.elevation().void_mask().size() == n)
      d.voids.assign(h.elevation().void_mask().begin(), h.elevation().void_mask().end());
    d.lighting = version;
    HorizonData& out = d.horizons;
    out.width = h.width();
    out.height = h.height();
    out.directions = h.directions();
    out.angles.resize(n * h.directions());
    std::memcpy(out.angles.data(), h.angles().data(), out.angles.size() * 2);
    out.normals.resize(n * 3);
    std::memcpy(out.normals.data(), h.normals().data(), out.normals.size() * 4);
    std::lock_guard lock(mutex_);
    delivered_[d.key] = version;
    ready_.push_back(std::move(d));
    // Go on while the program runs and some tile of the batch is still wanted and missing:
    // a camera that moved on cancels the rest.
    if (stop_) return false;
    for (const TileKey& k : wanted_)
      if (asked.count(k) && !delivered_.count(k)) return true;
    return false;
  });
  if (!s.ok() && s.error_code() != grpc::StatusCode::CANCELLED)
    throw CallFailed("StreamHorizonTiles", s);
}

TileData TileStreamer::fetchHorizonsOneByOne(const TileKey& key, std::uint64_t version) {
  TileData d;
  d.key = key;
  d.lighting = version;
  tilePlacement(terrain_, key, d.origin_x, d.origin_y, d.dx, d.dy);
  v1::GetHorizonTileRequest hr;
  hr.set_terrain(terrain_.name());
  hr.mutable_tile()->set_level(key.level);
  hr.mutable_tile()->set_x(key.x);
  hr.mutable_tile()->set_y(key.y);
  hr.set_half_float(true);
  *hr.mutable_void_fill() = voidFill_;
  fetchHeights(hr.tile(), d);
  v1::HorizonTile h;
  const grpc::Status s = client_.getHorizonTile(hr, h);
  if (!s.ok()) throw CallFailed("GetHorizonTile", s);
  HorizonData& out = d.horizons;
  out.width = h.width();
  out.height = h.height();
  out.directions = h.directions();
  out.angles.resize(h.angles().size() / 2);
  std::memcpy(out.angles.data(), h.angles().data(), out.angles.size() * 2);
  out.normals.resize(h.normals().size() / 4);
  std::memcpy(out.normals.data(), h.normals().data(), out.normals.size() * 4);
  return d;
}

void TileStreamer::run() {
  for (;;) {
    TileKey key;
    std::vector<TileKey> batch;
    bool withHeights = false;
    v1::LightingParameters lighting;
    std::uint64_t version = 0;
    {
      std::unique_lock lock(mutex_);
      // The nearest wanted tile that is missing, else the nearest with stale lighting.
      auto next = [&]() -> bool {
        if (version_.load() == 0) return false;  // no lighting yet
        if (refusedVersion_ == version_.load()) return false;  // refused: wait for new lighting
        const TileKey* stale = nullptr;
        for (const TileKey& k : wanted_) {
          auto it = delivered_.find(k);
          if (it == delivered_.end()) {
            key = k;
            withHeights = true;
            return true;
          }
          // Horizons do not depend on the lighting: a tile that has them is done.
          if (source_ == Source::kLightmaps && it->second != version_.load() && !stale) stale = &k;
        }
        if (!stale) return false;
        key = *stale;
        withHeights = false;
        return true;
      };
      wake_.wait(lock, [&] { return stop_ || next(); });
      if (stop_) return;
      lighting = lighting_;
      version = version_.load();
      if (source_ == Source::kHorizons) {
        // Horizons: the missing wanted tiles, nearest first, each once, in one stream of up
        // to batchSize_; a tile that failed alone waits its turn (parked_).
        const auto now = std::chrono::steady_clock::now();
        batch.clear();
        std::set<TileKey> inBatch;
        for (const TileKey& k : wanted_) {
          if (batch.size() >= batchSize_) break;
          auto parked = parked_.find(k);
          if (parked != parked_.end() && parked->second > now) continue;
          if (!delivered_.count(k) && inBatch.insert(k).second) batch.push_back(k);
        }
      }
    }
    if (source_ == Source::kHorizons && batch.empty()) {  // all missing tiles are parked
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      continue;
    }
    try {
      if (source_ == Source::kHorizons && oneByOne_) {
        TileData d = fetchHorizonsOneByOne(batch.front(), version);
        std::lock_guard lock(mutex_);
        delivered_[d.key] = version;
        ready_.push_back(std::move(d));
      } else if (source_ == Source::kHorizons) {
        fetchHorizons(batch, version);
        batchSize_ = std::min<std::size_t>(kMaxBatch, 2 * batchSize_);
      } else {
        TileData d = fetch(key, withHeights, lighting, version);
        std::lock_guard lock(mutex_);
        delivered_[key] = version;
        ready_.push_back(std::move(d));
      }
      std::lock_guard lock(mutex_);
      error_.clear();
    } catch (const CallFailed& e) {
      const grpc::StatusCode code = e.status.error_code();
      if (source_ == Source::kHorizons && !oneByOne_ && code == grpc::StatusCode::UNIMPLEMENTED) {
        oneByOne_ = true;  // a server before StreamHorizonTiles: a tile at a time
        continue;
      }
      if (source_ == Source::kHorizons && !client::isRefusal(e.status)) {
        // Over a limit: smaller streams. Another failure: find the tile that fails by asking
        // one at a time, and let that one wait 2 s so that the others come meanwhile.
        if (batch.size() == 1)
          parked_[batch.front()] = std::chrono::steady_clock::now() + std::chrono::seconds(2);
        batchSize_ = code == grpc::StatusCode::RESOURCE_EXHAUSTED ? std::max<std::size_t>(1, batchSize_ / 2) : 1;
      }
      const bool refused = client::isRefusal(e.status);
      {
        std::lock_guard lock(mutex_);
        error_ = e.what();
        if (refused) refusal_ = e.what(), refusedVersion_ = version;
      }
      if (!refused) std::this_thread::sleep_for(std::chrono::milliseconds(200));  // then retry
    } catch (const std::exception& e) {
      {
        std::lock_guard lock(mutex_);
        error_ = e.what();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // then retry
    }
  }
}

std::vector<TileKey> selectTiles(const v1::TerrainInfo& t, const FlyCamera& cam, double lod,
                                 std::size_t maxTiles) {
  const int top = t.levels() - 1;
  struct Candidate {
    TileKey key;
    double distance;
  };
  // The server's tiling of each level (TerrainInfo.level_tiling), not a formula of our own.
  auto tilesAt = [&](int level, int& nx, int& ny) {
    nx = level < t.level_tiling_size() ? t.level_tiling(level).tiles_x() : 0;
    ny = level < t.level_tiling_size() ? t.level_tiling(level).tiles_y() : 0;
  };
  auto distance = [&](const TileKey& k) {
    double ox, oy, dx, dy;
    tilePlacement(t, k, ox, oy, dx, dy);
    const double size = t.tile_size() * dx;
    const double cx = std::clamp(cam.x, ox, ox + size), cy = std::clamp(cam.y, oy - size, oy);
    const double z = 0.5 * (t.min_height() + t.max_height());
    return std::sqrt((cam.x - cx) * (cam.x - cx) + (cam.y - cy) * (cam.y - cy) +
                     (cam.z - z) * (cam.z - z));
  };
  // Nearest first: with the tile budget short, the detail goes where the camera is, not to
  // whichever corner a depth-first walk reaches first.
  auto farther = [](const Candidate& a, const Candidate& b) { return a.distance > b.distance; };
  std::vector<Candidate> open, leaves;
  int nx, ny;
  tilesAt(top, nx, ny);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) open.push_back({{top, x, y}, distance({top, x, y})});
  std::make_heap(open.begin(), open.end(), farther);
  while (!open.empty()) {
    std::pop_heap(open.begin(), open.end(), farther);
    const Candidate c = open.back();
    open.pop_back();
    double ox, oy, dx, dy;
    tilePlacement(t, c.key, ox, oy, dx, dy);
    const double size = t.tile_size() * dx;
    if (c.key.level > 0 && c.distance < lod * size && leaves.size() + open.size() + 4 <= maxTiles) {
      int cx, cy;
      tilesAt(c.key.level - 1, cx, cy);
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          const TileKey child{c.key.level - 1, 2 * c.key.x + i, 2 * c.key.y + j};
          if (child.x < cx && child.y < cy) {
            open.push_back({child, distance(child)});
            std::push_heap(open.begin(), open.end(), farther);
          }
        }
    } else {
      leaves.push_back(c);
    }
  }
  std::sort(leaves.begin(), leaves.end(),
            [](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });
  std::vector<TileKey> out;
  for (const Candidate& c : leaves) out.push_back(c.key);
  return out;
}

}  // namespace terralux::render
