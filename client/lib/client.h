// The terralux C++ client: a channel to one server or many (any gRPC target string, such as
// "dns:///terralux-headless:50051", balanced round robin), the RPCs, and tile assembly.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "connection.h"
#include "terralux/v1/terralux.grpc.pb.h"

namespace terralux::client {

class Client {
 public:
  // target: "host:port", "dns:///name:port", "ipv4:127.0.0.1:1,127.0.0.1:2", ...
  // Every call waits for the server to be ready and ends after `timeout` (a stream: in all).
  explicit Client(const std::string& target, std::chrono::seconds timeout = std::chrono::seconds(600));
  // The same over TLS when `connection` has a CA, with its token on mutating calls.
  Client(const std::string& target, const Connection& connection,
         std::chrono::seconds timeout = std::chrono::seconds(600));
  // Over a channel made elsewhere: an embedded server's in-process channel
  // (service/embedded_server.h), or one with the caller's own settings. `connection` gives
  // the token for mutating calls.
  explicit Client(std::shared_ptr<grpc::Channel> channel, const Connection& connection = {},
                  std::chrono::seconds timeout = std::chrono::seconds(600));

  // Waits up to the connection's connect timeout for the server; throws std::runtime_error
  // "cannot reach TARGET within N s" (with what the port answers, when that says why) if it
  // is not there. Calls themselves wait up to their timeout, so a program calls this first.
  void connect();

  // No call of this client goes past `deadline` (a command's bound, --timeout), whatever its
  // own timeout.
  void setDeadline(std::chrono::system_clock::time_point deadline);
  // Cancels the calls in flight (they end with CANCELLED at once) and every later one: for a
  // program that gives up while its threads wait on the server.
  void cancel();
  // Whether the server answers now, or connects within `within`.
  bool answering(std::chrono::milliseconds within);
  // A failed call's message, or "the server at TARGET stopped answering (...)" when it failed
  // for want of a server (UNAVAILABLE, DEADLINE_EXCEEDED) and none answers now.
  std::string explain(const grpc::Status& status);

  grpc::Status listTerrains(std::vector<v1::TerrainInfo>& out);
  grpc::Status getTerrain(const std::string& name, v1::TerrainInfo& out);
  grpc::Status getLightmap(const v1::GetLightmapRequest& request, v1::LightmapTile& out);
  // Calls onTile for every tile as it arrives; returns the stream's final status.
  grpc::Status streamLightmaps(const v1::StreamLightmapsRequest& request,
                               const std::function<void(const v1::LightmapTile&)>& onTile);
  // Every tile's horizons (and heights, with_elevation) in one stream, in the order they
  // finish; onTile returns false to cancel the rest (the status is then CANCELLED).
  grpc::Status streamHorizonTiles(const v1::StreamHorizonTilesRequest& request,
                                  const std::function<bool(const v1::HorizonTile&)>& onTile);
  grpc::Status getElevationTile(const v1::GetElevationTileRequest& request,
                                v1::ElevationTile& out);
  grpc::Status getHorizonTile(const v1::GetHorizonTileRequest& request, v1::HorizonTile& out);
  // The sky and sun tables of a series of lighting states, for relighting on the client.
  grpc::Status getSkyTable(const v1::GetSkyTableRequest& request, v1::SkyTable& out);
  // A terrain edit, with `token` (else the connection's) as the bearer token when there is one.
  grpc::Status deformTerrain(const v1::DeformTerrainRequest& request, v1::TerrainChange& out,
                             const std::string& token = "");
  // Calls onChange for every change as it happens until it returns false (or the timeout).
  grpc::Status watchTerrain(const v1::WatchTerrainRequest& request,
                            const std::function<bool(const v1::TerrainChange&)>& onChange);

  // Every tile of tiles [x0, x1] x [y0, y1] at `level`, each delivered exactly once, spread
  // over all replicas the target resolves to: `parallel` GetLightmap calls in flight, and
  // round robin puts consecutive calls on different replicas. A call that fails with
  // UNAVAILABLE, DEADLINE_EXCEEDED, RESOURCE_EXHAUSTED or ABORTED (a replica gone or busy) is
  // retried, up to maxAttempts in all with backoff from 100 ms, and lands on another
  // replica. onTile runs on one thread at a time. Returns OK or the first error that is not
  // retryable (or a retryable one that outlived its attempts).
  struct RegionStats {
    int tiles = 0, retries = 0;
    std::map<std::string, int> byReplica;  // ComputeStats.replica -> tiles
  };
  grpc::Status fetchRegion(const std::string& terrain, int level, int x0, int y0, int x1, int y1,
                           const v1::LightingParameters& lighting, int parallel, int maxAttempts,
                           const std::function<void(const v1::LightmapTile&)>& onTile,
                           RegionStats* stats = nullptr);

  v1::Terralux::Stub& stub() { return *stub_; }
  const std::string& target() const { return target_; }
  // RPCs this client has started (each call, each stream once; stub() calls not counted), so
  // that a program or a test can show that some work made no call.
  long calls() const { return calls_.load(); }

 private:
  std::string target_;
  Connection connection_;
  std::chrono::seconds timeout_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Terralux::Stub> stub_;
  std::atomic<long> calls_{0};
  class InFlight;
  std::mutex mutex_;
  std::set<grpc::ClientContext*> inFlight_;  // guarded by mutex_
  std::chrono::system_clock::time_point deadline_ =
      std::chrono::system_clock::time_point::max();  // guarded by mutex_
  bool cancelled_ = false;                           // guarded by mutex_
};

// A request the server refused for what it asks (a bad argument, an unknown terrain or tile, a
// missing or wrong token, a state that forbids it): asking again gets the same answer, so a
// caller reports it instead of retrying.
bool isRefusal(const grpc::Status& status);

// Linear RGB floats (3 per sample) of a tile in ENCODING_RGB_HALF or _FLOAT; throws
// std::runtime_error for another encoding or a size mismatch.
std::vector<float> decodeRgb(const v1::LightmapTile& tile);

// Tiles of one level stitched into one image (shared edges are identical, so later tiles
// overwrite earlier ones with the same values).
class Mosaic {
 public:
  // The image spans tiles [x0, x1] x [y0, y1] of size tile_size at a level whose grid is
  // levelWidth x levelHeight samples.
  Mosaic(int tileSize, int x0, int y0, int x1, int y1, int levelWidth, int levelHeight);
  // Neighbouring tiles share their edge samples; where their values differ (a windowed
  // terrain lights each tile from its own window) the first tile in row-major order holds
  // it, whatever order the tiles come in, so a mosaic is the same from run to run.
  void place(const v1::LightmapTile& tile);
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<float>& rgb() const { return rgb_; }
  int placed() const { return placed_; }

 private:
  int tileSize_, x0_, y0_, x1_, width_, height_, placed_ = 0;
  std::vector<float> rgb_;
  std::vector<int> holder_;  // per sample: the row-major rank of the tile whose value it holds
};

// A half-float RGB OpenEXR image (rgb: 3 floats per pixel, row 0 north). Written under a
// temporary name and renamed.
void writeExr(const std::string& path, int width, int height, const std::vector<float>& rgb);

// A plain (insecure) stub on a channel of its own: gRPC shares one connection per target
// otherwise, and load generators and flood tests need many clients from one process.
std::unique_ptr<v1::Terralux::Stub> stubOnOwnChannel(const std::string& target, int channel);

}  // namespace terralux::client
