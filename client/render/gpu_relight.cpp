#include "gpu_relight.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "gl_context.h"
#include "gl_program.h"
#include "gpu_relight_shaders.h"

namespace terralux::render {

namespace {

using namespace relight_shaders;

unsigned floatTarget(int w, int h) {
  unsigned t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, w, h, 0, GL_RGBA, GL_FLOAT, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  return t;
}

int uniform(unsigned program, const char* name) { return glGetUniformLocation(program, name); }

// IEEE 754 binary16 (GetHorizonTile's half floats) to float.
float halfToFloat(std::uint16_t bits) {
  const int exponent = (bits >> 10) & 31, fraction = bits & 1023;
  const float sign = bits & 0x8000 ? -1.0f : 1.0f;
  if (exponent == 31) return fraction ? NAN : sign * INFINITY;
  if (exponent == 0) return sign * std::ldexp(static_cast<float>(fraction), -24);
  return sign * std::ldexp(1.0f + fraction / 1024.0f, exponent - 15);
}

}  // namespace

GpuRelight::GpuRelight() {
  directProgram_ = linkProgram(kFullScreen, kDirect);
  rowsProgram_ = linkProgram(kFullScreen, kRows);
  finalProgram_ = linkProgram(kFullScreen, kFinal);
  glUseProgram(directProgram_);
  glUniform1i(uniform(directProgram_, "horizons"), 0);
  glUniform1i(uniform(directProgram_, "normals"), 1);
  glUniform1i(uniform(directProgram_, "skyTable"), 2);
  glUniform1i(uniform(directProgram_, "effective"), 3);
  glUseProgram(rowsProgram_);
  glUniform1i(uniform(rowsProgram_, "direct"), 0);
  glUniform1i(uniform(rowsProgram_, "west"), 1);
  glUniform1i(uniform(rowsProgram_, "east"), 2);
  glUseProgram(finalProgram_);
  glUniform1i(uniform(finalProgram_, "direct"), 0);
  glUniform1i(uniform(finalProgram_, "rows"), 1);
  glUniform1i(uniform(finalProgram_, "north"), 2);
  glUniform1i(uniform(finalProgram_, "south"), 3);
  glUseProgram(0);
  glGenVertexArrays(1, &vao_);
  glGenFramebuffers(1, &fbo_);
}

GpuRelight::~GpuRelight() {
  for (auto& [key, t] : tiles_) release(t);
  glDeleteTextures(1, &skyTable_);
  glDeleteFramebuffers(1, &fbo_);
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(directProgram_);
  glDeleteProgram(rowsProgram_);
  glDeleteProgram(finalProgram_);
}

void GpuRelight::release(Tile& t) {
  const unsigned textures[] = {t.horizons, t.effective, t.normals, t.direct, t.rows, t.light};
  glDeleteTextures(6, textures);
  t = {};
}

void GpuRelight::setTile(const TileKey& key, const HorizonData& h) {
  const std::size_t n = static_cast<std::size_t>(h.width) * h.height;
  if (h.angles.size() != n * h.directions || h.normals.size() != n * 3)
    throw GlError("horizon tile sizes do not match its width, height and directions");
  if (h.directions < 4 || h.directions > kMaxDirections)
    throw GlError("horizon tiles of " + std::to_string(h.directions) + " directions: the relight "
                  "shader takes 4 to " + std::to_string(kMaxDirections));
  removeTile(key);
  Tile t;
  t.width = h.width;
  t.height = h.height;
  t.directions = h.directions;
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  // Half floats as they came over the wire: 2 bytes a direction and sample on the GPU too.
  glGenTextures(1, &t.horizons);
  glBindTexture(GL_TEXTURE_2D_ARRAY, t.horizons);
  glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_R16F, h.width, h.height, h.directions, 0, GL_RED,
               GL_HALF_FLOAT, h.angles.data());
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  // What depends on the terrain only, once per tile: the effective horizons and the sky
  // view factor (docs/design.md, "The lighting model"), which the shader would otherwise recompute
  // every frame (an arctangent and three sines per direction and texel).
  std::vector<float> effective(n * h.directions), normalSvf(n * 4);
  std::vector<double> sinAz(h.directions), cosAz(h.directions);
  for (int k = 0; k < h.directions; ++k) {
    sinAz[k] = std::sin(2 * M_PI * k / h.directions);
    cosAz[k] = std::cos(2 * M_PI * k / h.directions);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const float nx = h.normals[3 * i], ny = h.normals[3 * i + 1], nz = h.normals[3 * i + 2];
    double svf = 0;
    bool isVoid = false;
    for (int k = 0; k < h.directions; ++k) {
      const double a = nx * sinAz[k] + ny * cosAz[k];
      const double tangent = std::atan(-a / nz);
      const float raw = halfToFloat(h.angles[k * n + i]);
      isVoid = isVoid || std::isnan(raw);
      const double e = std::clamp(std::max(std::isnan(raw) ? tangent : raw, tangent), 0.0, M_PI / 2);
      effective[k * n + i] = static_cast<float>(e);
      svf += a * (M_PI / 2 - e - std::sin(e) * std::cos(e)) + nz * std::cos(e) * std::cos(e);
    }
    normalSvf[4 * i] = nx;
    normalSvf[4 * i + 1] = ny;
    normalSvf[4 * i + 2] = nz;
    normalSvf[4 * i + 3] = isVoid ? -1.0f : static_cast<float>(std::clamp(svf / h.directions, 0.0, 1.0));
  }
  glGenTextures(1, &t.effective);  // half floats: 0.03 degrees at most, a third of the
                                   // server's own table step
  glBindTexture(GL_TEXTURE_2D_ARRAY, t.effective);
  glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_R16F, h.width, h.height, h.directions, 0, GL_RED,
               GL_FLOAT, effective.data());
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glGenTextures(1, &t.normals);
  glBindTexture(GL_TEXTURE_2D, t.normals);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, h.width, h.height, 0, GL_RGBA, GL_FLOAT,
               normalSvf.data());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  t.direct = floatTarget(h.width, h.height);
  t.rows = floatTarget(h.width, h.height);
  t.light = floatTarget(h.width, h.height);
  tiles_.emplace(key, t);
}

void GpuRelight::removeTile(const TileKey& key) {
  auto it = tiles_.find(key);
  if (it == tiles_.end()) return;
  release(it->second);
  tiles_.erase(it);
}

void GpuRelight::setState(const RelightState& s) {
  const bool tableChanged = s.sectors != state_.sectors || s.entries != state_.entries;
  state_ = s;
  if (!tableChanged || s.entries < 2 || s.sectors.empty()) return;
  // Rows k: F_k; rows D + k: G_k, each RGB over the entries.
  const int d = static_cast<int>(s.sectors.size() / (6 * static_cast<std::size_t>(s.entries)));
  std::vector<float> texels(static_cast<std::size_t>(2 * d) * s.entries * 3);
  for (int k = 0; k < d; ++k)
    for (int j = 0; j < s.entries; ++j)
      for (int c = 0; c < 3; ++c) {
        const float* e = &s.sectors[(static_cast<std::size_t>(k) * s.entries + j) * 6];
        texels[(static_cast<std::size_t>(k) * s.entries + j) * 3 + c] = e[c];
        texels[(static_cast<std::size_t>(d + k) * s.entries + j) * 3 + c] = e[3 + c];
      }
  if (!skyTable_ || d != skyDirections_) {
    glDeleteTextures(1, &skyTable_);
    skyTable_ = floatTarget(s.entries, 2 * d);
    skyDirections_ = d;
  }
  glBindTexture(GL_TEXTURE_2D, skyTable_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, s.entries, 2 * d, 0, GL_RGB, GL_FLOAT, texels.data());
}

void GpuRelight::relight(const RelightSwitches& switches, const std::vector<TileKey>& which) {
  // The tiles relit together; a neighbour outside them counts as the terrain's edge.
  std::map<TileKey, const Tile*> set;
  if (which.empty()) {
    for (const auto& [key, t] : tiles_) set.emplace(key, &t);
  } else {
    for (const TileKey& k : which)
      if (auto it = tiles_.find(k); it != tiles_.end()) set.emplace(k, &it->second);
  }
  auto neighbour = [&](const TileKey& k, int dx, int dy) -> const Tile* {
    auto it = set.find({k.level, k.x + dx, k.y + dy});
    return it == set.end() ? nullptr : it->second;
  };
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glBindVertexArray(vao_);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  // Three passes over all tiles, so that each box reads its neighbours' finished inputs.
  for (const auto& [key, t] : set) directPass(*t, switches);
  const bool box = switches.interreflection == RelightSwitches::Bounce::kNeighbourhood;
  if (box)
    for (const auto& [key, t] : set) rowsPass(*t, neighbour(key, -1, 0), neighbour(key, 1, 0));
  for (const auto& [key, t] : set)
    finalPass(*t, switches, box ? neighbour(key, 0, -1) : nullptr, box ? neighbour(key, 0, 1) : nullptr);
  glActiveTexture(GL_TEXTURE0);
  glBindVertexArray(0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glUseProgram(0);
}

void GpuRelight::into(const Tile& t, unsigned texture) const {
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture, 0);
  glViewport(0, 0, t.width, t.height);
}

void GpuRelight::directPass(const Tile& t, const RelightSwitches& sw) {
  const RelightState& s = state_;
  const bool skyOn = sw.sky && skyTable_ && skyDirections_ == t.directions;
  into(t, t.direct);
  glUseProgram(directProgram_);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D_ARRAY, t.horizons);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, t.normals);
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, skyTable_);
  glActiveTexture(GL_TEXTURE3);
  glBindTexture(GL_TEXTURE_2D_ARRAY, t.effective);
  float sinAz[kMaxDirections], cosAz[kMaxDirections];
  for (int k = 0; k < t.directions; ++k) {
    sinAz[k] = static_cast<float>(std::sin(2 * M_PI * k / t.directions - s.convergence));
    cosAz[k] = static_cast<float>(std::cos(2 * M_PI * k / t.directions - s.convergence));
  }
  glUniform1fv(uniform(directProgram_, "sinAzimuth"), t.directions, sinAz);
  glUniform1fv(uniform(directProgram_, "cosAzimuth"), t.directions, cosAz);
  const double ce = std::cos(s.sun_elevation);
  glUniform3f(uniform(directProgram_, "sunDirection"),
              static_cast<float>(std::sin(s.sun_azimuth) * ce),
              static_cast<float>(std::cos(s.sun_azimuth) * ce),
              static_cast<float>(std::sin(s.sun_elevation)));
  glUniform1i(uniform(directProgram_, "directions"), t.directions);
  glUniform1i(uniform(directProgram_, "entries"), s.entries);
  glUniform1f(uniform(directProgram_, "sunAzimuth"),
              static_cast<float>(s.sun_azimuth + s.convergence));
  glUniform1f(uniform(directProgram_, "sunElevation"), static_cast<float>(s.sun_elevation));
  glUniform1f(uniform(directProgram_, "sunRadius"), static_cast<float>(s.sun_radius));
  glUniform3f(uniform(directProgram_, "dni"), s.dni[0], s.dni[1], s.dni[2]);
  glUniform1i(uniform(directProgram_, "sunOn"), sw.sun);
  glUniform1i(uniform(directProgram_, "skyOn"), skyOn);
  glUniform1i(uniform(directProgram_, "shadowsOn"), sw.shadows);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

void GpuRelight::rowsPass(const Tile& t, const Tile* west, const Tile* east) {
  into(t, t.rows);
  glUseProgram(rowsProgram_);
  const unsigned textures[] = {t.direct, west ? west->direct : t.direct, east ? east->direct : t.direct};
  for (int unit = 0; unit < 3; ++unit) {
    glActiveTexture(GL_TEXTURE0 + unit);
    glBindTexture(GL_TEXTURE_2D, textures[unit]);
  }
  glUniform1i(uniform(rowsProgram_, "hasWest"), west != nullptr);
  glUniform1i(uniform(rowsProgram_, "hasEast"), east != nullptr);
  glUniform1i(uniform(rowsProgram_, "radius"), state_.interreflection_radius);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

void GpuRelight::finalPass(const Tile& t, const RelightSwitches& sw, const Tile* north,
                           const Tile* south) {
  into(t, t.light);
  glUseProgram(finalProgram_);
  const unsigned textures[] = {t.direct, t.rows, north ? north->rows : t.rows,
                               south ? south->rows : t.rows};
  for (int unit = 0; unit < 4; ++unit) {
    glActiveTexture(GL_TEXTURE0 + unit);
    glBindTexture(GL_TEXTURE_2D, textures[unit]);
  }
  glUniform1i(uniform(finalProgram_, "hasNorth"), north != nullptr);
  glUniform1i(uniform(finalProgram_, "hasSouth"), south != nullptr);
  glUniform1i(uniform(finalProgram_, "mode"), static_cast<int>(sw.interreflection));
  glUniform1i(uniform(finalProgram_, "radius"), state_.interreflection_radius);
  const auto& a = state_.albedo;
  glUniform3f(uniform(finalProgram_, "albedo"), a[0], a[1], a[2]);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

unsigned GpuRelight::lightTexture(const TileKey& key) const {
  auto it = tiles_.find(key);
  return it == tiles_.end() ? 0 : it->second.light;
}

std::vector<float> GpuRelight::readLighting(const TileKey& key) const {
  auto it = tiles_.find(key);
  if (it == tiles_.end()) return {};
  const Tile& t = it->second;
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.light, 0);
  std::vector<float> rgba(static_cast<std::size_t>(t.width) * t.height * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, t.width, t.height, GL_RGBA, GL_FLOAT, rgba.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  std::vector<float> rgb(static_cast<std::size_t>(t.width) * t.height * 3);
  for (std::size_t i = 0; i < rgb.size() / 3; ++i)
    for (int c = 0; c < 3; ++c) rgb[3 * i + c] = rgba[4 * i + c];
  return rgb;
}

}  // namespace terralux::render
