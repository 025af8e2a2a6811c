// Keeps the tiles around the camera coming from the server on a background thread: the
// render thread says which tiles it wants and takes what has arrived, never waiting on the
// network. A new time of day (or any lighting change) relights every wanted tile: the
// seed's "lightmap updated every few seconds in a background thread".
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "camera.h"
#include "client.h"
#include "tile_data.h"

namespace terralux::render {

class TileStreamer {
 public:
  // What comes with a tile's heights: the server's lightmap for the current lighting (and again
  // whenever the lighting changes), or its horizons once (StreamHorizonTiles: every missing
  // tile's heights and half-float horizons in one call), for a relight on the client's GPU:
  // then the lighting never causes a call.
  enum class Source { kLightmaps, kHorizons };
  // callTimeout: how long one call may wait for the server. voidFill: how voids come (heights,
  // lightmaps and horizons of the filled terrain with VOID_FILL_INTERPOLATE); each tile's
  // void mask comes with it either way.
  TileStreamer(const std::string& target, const client::Connection& connection,
               const v1::TerrainInfo& terrain, Source source = Source::kLightmaps,
               std::chrono::seconds callTimeout = std::chrono::seconds(120),
               const v1::VoidFill& voidFill = {});
  ~TileStreamer();
  TileStreamer(const TileStreamer&) = delete;
  TileStreamer& operator=(const TileStreamer&) = delete;

  // The tiles to have, nearest first (replaces the previous list).
  void want(const std::vector<TileKey>& tiles);
  // New lighting for every wanted tile (encoding is forced to linear float RGB).
  void setLighting(const v1::LightingParameters& lighting);
  std::uint64_t lightingVersion() const { return version_.load(); }
  // What has arrived since the last call: new tiles (heights and lightmap) and relit ones
  // (heights empty, lightmap for `lighting`).
  std::vector<TileData> takeReady();
  // Every wanted tile has arrived with the current lighting (and been taken).
  bool settled() const;
  // RPCs the streamer's client has made so far.
  long calls() const { return client_.calls(); }
  // Its client, for a deadline over all its calls and for what a failure means.
  client::Client& client() { return client_; }
  // The last failed call's message (the tile is retried); empty while all is well.
  std::string lastError() const;
  // The server's message when it refused a request for the current lighting (client::isRefusal:
  // asking again would get the same answer, so nothing more is asked until the lighting
  // changes); empty otherwise.
  std::string refusal() const;

 private:
  void run();
  // A tile's heights (when new) and lightmap, by unary calls.
  TileData fetch(const TileKey& key, bool withHeights, const v1::LightingParameters& lighting,
                 std::uint64_t version);
  void fetchHeights(const v1::TileId& id, TileData& d);
  // Horizons and heights of `keys` in one StreamHorizonTiles call; each is ready as it comes.
  // The call is cancelled once no tile of it is wanted any more, or the streamer stops.
  void fetchHorizons(const std::vector<TileKey>& keys, std::uint64_t version);
  // The same by unary calls, for a server without StreamHorizonTiles.
  TileData fetchHorizonsOneByOne(const TileKey& key, std::uint64_t version);

  client::Client client_;
  v1::TerrainInfo terrain_;
  Source source_;
  v1::VoidFill voidFill_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<TileKey> wanted_;                  // guarded by mutex_
  std::map<TileKey, std::uint64_t> delivered_;   // lighting version delivered; guarded
  std::vector<TileData> ready_;                  // guarded by mutex_
  v1::LightingParameters lighting_;              // guarded by mutex_
  std::atomic<std::uint64_t> version_{0};
  std::string error_;                            // guarded by mutex_
  std::string refusal_;                          // guarded by mutex_
  std::uint64_t refusedVersion_ = 0;             // the lighting refused; guarded by mutex_
  bool stop_ = false;                            // guarded by mutex_
  // The horizon streams' state, the streamer's thread's own: tiles per stream (halved over a
  // server limit, 1 after a failure, doubled after a success), tiles that failed alone and
  // wait until then, and whether the server lacks StreamHorizonTiles.
  static constexpr std::size_t kMaxBatch = 64;
  std::size_t batchSize_ = 16;
  std::map<TileKey, std::chrono::steady_clock::time_point> parked_;
  bool oneByOne_ = false;
  std::thread thread_;
};

// The tiles to draw for a camera: a quadtree over the pyramid, refined where a tile is near
// (closer than lod times its size), at most maxTiles, nearest first. Leaves cover the
// terrain once.
std::vector<TileKey> selectTiles(const v1::TerrainInfo& terrain, const FlyCamera& camera,
                                 double lod = 1.5, std::size_t maxTiles = 256);

// World position of a tile's sample (0, 0), and its sample spacing, at its level.
void tilePlacement(const v1::TerrainInfo& terrain, const TileKey& key, double& originX,
                   double& originY, double& dx, double& dy);

}  // namespace terralux::render
