// terralux-view's relight on the GPU: the sky tables of a day (or a turn of the sun) fetched
// in one GetSkyTable call, the state of the moment interpolated from them, and each arrived
// tile's horizons relit by GpuRelight into the texture the renderer draws with. A time-of-day
// change costs the next frame's relight pass and no call, while the series covers it.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "client.h"
#include "gpu_relight.h"
#include "renderer.h"
#include "sky_states.h"

namespace terralux::render {

class ClientLighting {
 public:
  // `lighting`: the viewer's (sun or time and place, sky, interreflection); byTime: positions
  // are UTC seconds, else the sun's azimuth in degrees. Needs a current GL 3.3 core context.
  ClientLighting(const std::string& target, const client::Connection& connection,
                 std::string terrain, const v1::LightingParameters& lighting, bool byTime);

  // A series covering `position` (one call when the one held does not). Throws
  // std::runtime_error with the server's message when refused.
  void ensure(double position);
  // An arrived tile: its horizons on the GPU, drawn with the GPU's lighting.
  void addTile(const TileData& tile, Renderer& renderer);
  // Relights `tiles` for `position` with the viewer's switches (lighting's disable_* flags and
  // interreflection form), unless nothing changed since the last relight (the time paused, no
  // new tile) and `force` is false.
  void relight(double position, const v1::LightingParameters& switches,
               const std::vector<TileKey>& tiles, bool force = false);
  long calls() const { return client_.calls(); }
  client::Client& client() { return client_; }
  GpuRelight& gpu() { return gpu_; }

 private:
  double inSeries(double position) const;
  client::Client client_;
  std::string terrain_;
  v1::LightingParameters lighting_;
  bool byTime_;
  GpuRelight gpu_;
  std::optional<SkyStates> states_;
  // What the last relight was for, so that an unchanged frame does not repeat it.
  struct Done {
    double position = 0;
    int switches = -1;
    std::vector<TileKey> tiles;
    long uploads = -1;
    bool operator==(const Done&) const = default;
  } done_;
  long uploads_ = 0;  // tiles added so far
};

}  // namespace terralux::render
