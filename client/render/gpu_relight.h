// Relighting on the GPU from streamed horizons: per tile the horizon angles (one half-float
// layer per direction) and normals stay in textures, and a GLSL 3.3 pass per frame renders
// the tile's irradiance into a float texture that the terrain renderer multiplies with the
// colour, as it does the server's lightmap. The lighting model is the server's
// (docs/design.md, "The lighting model"): the sun's disc softly cut by the horizon interpolated to
// its azimuth, the sky from the service's per-sector table (GetSkyTable), the sky view
// factor in closed form, and the interreflection form asked for.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <vector>

#include "tile_data.h"

namespace terralux::render {

// One lighting state in the terms of the shader (GetSkyTable's, already in the grid frame).
struct RelightState {
  double sun_azimuth = 0;    // grid azimuth (radians), clockwise from grid north
  double sun_elevation = 0;  // radians
  double sun_radius = 0;     // radians, > 0
  // Horizon direction k's grid azimuth is k 2 pi / D - convergence (radians): direction k is
  // true azimuth k 360 / D at the terrain's centre (TerrainInfo.convergence_deg).
  double convergence = 0;
  std::array<float, 3> dni{};      // direct normal irradiance (W/m^2)
  std::vector<float> sectors;      // D * entries * 6: SkyState.sectors
  int entries = 0;
  std::array<float, 3> albedo{0.2f, 0.2f, 0.2f};
  int interreflection_radius = 16;
};

// The switches, applied in the shader (no server call).
struct RelightSwitches {
  bool sun = true, sky = true, shadows = true;
  enum class Bounce { kNone = 1, kNeighbourhood = 2, kLocal = 3 } interreflection =
      Bounce::kNeighbourhood;  // the proto's Interreflection numbers
};

class GpuRelight {
 public:
  // Needs a current OpenGL 3.3 core context; throws GlError if the programs do not build.
  GpuRelight();
  ~GpuRelight();
  GpuRelight(const GpuRelight&) = delete;
  GpuRelight& operator=(const GpuRelight&) = delete;

  void setTile(const TileKey& key, const HorizonData& horizons);
  void removeTile(const TileKey& key);
  bool has(const TileKey& key) const { return tiles_.count(key) != 0; }
  // The sky table and sun for the next relight (uploads the table when it changed).
  void setState(const RelightState& state);
  // Renders the lighting of `which` (all tiles when empty) into their textures; the
  // neighbourhood interreflection's window reaches into the neighbours among them (same level;
  // one missing counts as the terrain's edge). Leaves the
  // draw framebuffer unbound (0) and the viewport changed: bind the target afterwards.
  void relight(const RelightSwitches& switches, const std::vector<TileKey>& which = {});
  // The tile's irradiance texture (RGBA32F, rgb = W/m^2), 0 when the tile is not there.
  unsigned lightTexture(const TileKey& key) const;
  // The tile's irradiance as read back from that texture: 3 floats per sample, row 0 north.
  std::vector<float> readLighting(const TileKey& key) const;

 private:
  struct Tile {
    int width = 0, height = 0, directions = 0;
    // horizons: raw (half floats, for the sun); effective: for the sky; normals: with the
    // sky view factor in alpha (-1 on voids).
    unsigned horizons = 0, effective = 0, normals = 0, direct = 0, rows = 0, light = 0;
  };
  void release(Tile& t);
  void into(const Tile& t, unsigned texture) const;  // the pass's target and viewport
  void directPass(const Tile& t, const RelightSwitches& switches);
  // Neighbourhood interreflection: the box's row sums, reaching into the tiles beside.
  void rowsPass(const Tile& t, const Tile* west, const Tile* east);
  void finalPass(const Tile& t, const RelightSwitches& switches, const Tile* north,
                 const Tile* south);

  unsigned directProgram_ = 0, rowsProgram_ = 0, finalProgram_ = 0;
  unsigned vao_ = 0, fbo_ = 0, skyTable_ = 0;
  RelightState state_;
  int skyDirections_ = 0;
  std::map<TileKey, Tile> tiles_;
};

}  // namespace terralux::render
