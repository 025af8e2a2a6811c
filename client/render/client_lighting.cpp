#include "client_lighting.h"

#include <cmath>
#include <stdexcept>

#include "iso8601.h"

namespace terralux::render {

namespace {
// A day in steps of 15 minutes, or a turn of the sun in steps of 7.5 degrees: small (25 KB a
// state at 16 directions and 65 entries) and linear in between.
constexpr double kDaySeconds = 86400;
constexpr int kDaySteps = 96;
constexpr int kTurnSteps = 48;

}  // namespace

ClientLighting::ClientLighting(const std::string& target, const client::Connection& connection,
                               std::string terrain, const v1::LightingParameters& lighting,
                               bool byTime)
    : client_(target, connection, std::chrono::seconds(60)), terrain_(std::move(terrain)),
      lighting_(lighting), byTime_(byTime) {
  // The table with every light on; the switches are the shader's.
  lighting_.set_disable_sun(false);
  lighting_.set_disable_sky(false);
  lighting_.set_disable_shadows(false);
}

void ClientLighting::ensure(double position) {
  if (states_ && states_->covers(inSeries(position))) return;
  v1::GetSkyTableRequest r;
  r.set_terrain(terrain_);
  *r.mutable_lighting() = lighting_;
  if (byTime_) {
    // The whole second: the series' first state is then exactly `position` or before it.
    r.mutable_lighting()->clear_sun();
    r.mutable_lighting()->set_time(options::formatIso8601(position));
    r.set_time_end(options::formatIso8601(std::floor(position) + kDaySeconds));
    r.set_steps(kDaySteps);
  } else {
    r.mutable_lighting()->clear_time();
    r.mutable_lighting()->mutable_sun()->set_azimuth_deg(std::fmod(std::fmod(position, 360) + 360, 360));
    r.set_azimuth_end_deg(r.lighting().sun().azimuth_deg() + 360);
    r.set_steps(kTurnSteps);
  }
  v1::SkyTable table;
  const grpc::Status s = client_.getSkyTable(r, table);
  if (!s.ok()) throw std::runtime_error("GetSkyTable: " + s.error_message());
  states_.emplace(std::move(table));
}

double ClientLighting::inSeries(double position) const {
  if (byTime_ || !states_) return position;
  // A turn of the sun, unwrapped from its first state: every azimuth is in it.
  return states_->first() + std::fmod(std::fmod(position - states_->first(), 360) + 360, 360);
}

void ClientLighting::addTile(const TileData& tile, Renderer& renderer) {
  if (tile.horizons.angles.empty()) return;
  gpu_.setTile(tile.key, tile.horizons);
  ++uploads_;
  renderer.useLightTexture(tile.key, gpu_.lightTexture(tile.key));
}

void ClientLighting::relight(double position, const v1::LightingParameters& l,
                             const std::vector<TileKey>& tiles, bool force) {
  const Done now{position,
                 l.disable_sun() | l.disable_sky() << 1 | l.disable_shadows() << 2 |
                     static_cast<int>(l.interreflection()) << 3,
                 tiles, uploads_};
  if (!force && now == done_) return;
  done_ = now;
  ensure(position);
  gpu_.setState(states_->at(inSeries(position)));
  RelightSwitches sw;
  sw.sun = !l.disable_sun();
  sw.sky = !l.disable_sky();
  sw.shadows = !l.disable_shadows();
  sw.interreflection = l.interreflection() == v1::INTERREFLECTION_NONE
                           ? RelightSwitches::Bounce::kNone
                       : l.interreflection() == v1::INTERREFLECTION_LOCAL
                           ? RelightSwitches::Bounce::kLocal
                           : RelightSwitches::Bounce::kNeighbourhood;
  gpu_.relight(sw, tiles);
}

}  // namespace terralux::render
