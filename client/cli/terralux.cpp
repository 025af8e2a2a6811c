// terralux: the command-line client of terralux-server.
//   terralux --server ADDR info
//   terralux --server ADDR lightmap --terrain NAME (--sun AZ,EL | --time ISO8601 [--lat DEG
//            --lon DEG]) --out DIR [--level L] [--tiles X0,Y0,X1,Y1] [--sky MODEL] [--no-sky]
//            [--no-sun] [--sun-horizon own|interpolated] [--horizon-tolerance DEG]
//            [--interreflection-tolerance F] [--fill-voids SAMPLES]
//   terralux --server ADDR timelapse --terrain NAME --time T0 --time-end T1 --steps N --out DIR
//            (or --sun AZ,EL --to-azimuth AZ instead of the times)
//   terralux --servers ADDR[,ADDR...] deform --terrain NAME --rect X0,Y0,W,H
//            (--crater DEPTH | --set H | --add H) [--token-file F] [--expect-version V]
//   terralux --server ADDR watch --terrain NAME [--since V] [--count N]
// Any command: [--tls-ca CA [--tls-cert CERT --tls-key KEY]] [--connect-timeout S].
#include <cmath>
#include <csignal>
#include <cstdio>
#include <algorithm>
#include <fstream>
#include <limits>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "client.h"
#include "lighting_names.h"
#include "options.h"
#include "progress.h"

namespace {

using terralux::client::Client;
namespace v1 = terralux::v1;

using terralux::options::Option;
using terralux::options::Options;
using terralux::options::UsageError;
using Args = Options;

constexpr double kMaxIndex = 1 << 24;  // tile and sample indices
constexpr double kMaxHeight = 20000;   // metres, either way: more than any terrain on earth
constexpr long long kMaxVersion = 1LL << 62;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Every option of every command, with its range: all are checked before the first call.
const std::vector<Option>& specs() {
  static const std::vector<Option> s = terralux::client::withConnectionOptions({
      Option("server", "HOST:PORT", "the server (any gRPC target)"),
      Option("servers", "HOST:PORT,...", "deform: every replica, in turn"),
      Option("terrain", "NAME", "terrain to light or edit"),
      Option("out", "DIR", "lightmap, timelapse: write the EXR tiles and mosaic here"),
      Option("sun", "AZ,EL", "sun azimuth (from true north) and elevation in degrees")
          .list({{"azimuth"}, {"elevation", -90, 90}}),
      Option("time", "ISO8601", "UTC time for the sun (e.g. 2024-06-21T10:00:00Z)"),
      Option("time-end", "ISO8601", "timelapse: the last step's time"),
      Option("lat", "DEG", "latitude for --time on terrains without a CRS").number(-90, 90),
      Option("lon", "DEG", "longitude for --time on terrains without a CRS, east positive")
          .number(-180, 360, false, true),
      Option("level", "L", "pyramid level").integer(0, 30).byDefault(0),
      Option("tiles", "X0,Y0,X1,Y1", "tiles [X0, X1] x [Y0, Y1] of the level (default: all)")
          .list({{"x0", 0, kMaxIndex}, {"y0", 0, kMaxIndex}, {"x1", 0, kMaxIndex},
                 {"y1", 0, kMaxIndex}}),
      Option("sky", "MODEL", "sky model").choice("sky model", terralux::client::skyNames())
          .byDefault("clear"),
      Option("no-sky", "", "no sky light"),
      Option("no-sun", "", "no direct sun"),
      Option("sun-horizon", "KIND", "the sun's horizon: own (swept at the sun's azimuth, one "
                                    "direction more per tile and step) or interpolated")
          .choice("sun horizon", terralux::client::sunHorizonNames())
          .byDefault("own"),
      // The tolerances' ranges are the service's to check (its message comes back), so that
      // the end-to-end test sees the service refuse them.
      Option("horizon-tolerance", "DEG", "adaptive quality: per tile, the fewest directions "
                                         "within this many degrees of horizon, in [0, 45], "
                                         "0 = fixed")
          .number(-kInf, kInf),
      Option("interreflection-tolerance", "F", "adaptive quality: leave the bounce out where it "
                                               "changes the light by less than this fraction, "
                                               "in [0, 1)")
          .number(-kInf, kInf),
      Option("fill-voids", "SAMPLES", "lightmap, timelapse: voids lit as ground filled from the "
                                      "samples within this distance (gdal_fillnodata.py -md)")
          .number(0, 10000, true),
      Option("parallel", "N", "lightmap: N GetLightmap calls at once over all replicas")
          .integer(1, 256),
      Option("attempts", "K", "with --parallel: tries per tile").integer(1, 100).byDefault(5),
      Option("steps", "N", "timelapse: steps after the first").integer(1, 100000),
      Option("to-azimuth", "AZ", "timelapse with --sun: the last step's sun azimuth")
          .number(-kInf, kInf),
      Option("rect", "X0,Y0,W,H", "deform: the samples to edit at level 0")
          .list({{"x0", 0, kMaxIndex}, {"y0", 0, kMaxIndex}, {"width", 1, kMaxIndex},
                 {"height", 1, kMaxIndex}}),
      Option("crater", "DEPTH", "deform: a bowl this many metres deep").number(0, kMaxHeight, true),
      Option("set", "H", "deform: set the heights to H metres").number(-kMaxHeight, kMaxHeight),
      Option("add", "H", "deform: add H metres").number(-kMaxHeight, kMaxHeight),
      Option("expect-version", "V", "deform: only if the terrain is at version V")
          .integer(0, kMaxVersion),
      Option("since", "V", "watch: changes after version V").integer(0, kMaxVersion),
      Option("count", "N", "watch: stop after N changes (default: never)").integer(1, 1 << 30),
      Option("timeout", "S", "give up on the command after S seconds (default: 600; watch: "
                             "none)")
          .number(0, 30 * 86400, true),
      Option("help", "", "show this help"),
  });
  return s;
}

// A failed call as one line: what the server said, or that it stopped answering.
void check(Client& client, const grpc::Status& s, const std::string& what) {
  if (!s.ok())
    throw std::runtime_error(what + ": " + client.explain(s) + " (gRPC code " +
                             std::to_string(static_cast<int>(s.error_code())) + ")");
}

int info(Client& client) {
  std::vector<v1::TerrainInfo> terrains;
  check(client, client.listTerrains(terrains), "ListTerrains");
  for (const auto& t : terrains)
    std::printf("%s: %d x %d samples, cell %.3f x %.3f m, %d levels, tiles %d x %d of %d, "
                "heights %.1f..%.1f m, %s, version %llu, edit digest %016llx\n",
                t.name().c_str(), t.width(), t.height(), t.cell_size_x(), t.cell_size_y(),
                t.levels(), t.tiles_x(), t.tiles_y(), t.tile_size(), t.min_height(),
                t.max_height(), t.crs_wkt().empty() ? "local grid" : "georeferenced",
                static_cast<unsigned long long>(t.version()),
                static_cast<unsigned long long>(t.edit_digest()));
  return 0;
}

int lightmap(Client& client, const Args& a, bool timelapse) {
  const std::string name = a.required("terrain"), out = a.required("out");
  v1::TerrainInfo t;
  check(client, client.getTerrain(name, t), "GetTerrain");
  v1::StreamLightmapsRequest req;
  req.set_terrain(name);
  const int level = static_cast<int>(a.integer("level"));
  req.set_level(level);
  if (level >= t.level_tiling_size())
    throw UsageError("--level: " + std::to_string(level) + " is out of range [0, " +
                     std::to_string(t.level_tiling_size() - 1) + "] for " + name);
  const v1::LevelTiling& tiling = t.level_tiling(level);
  const int levelW = tiling.width(), levelH = tiling.height();
  int x0 = 0, y0 = 0, x1 = tiling.tiles_x() - 1, y1 = tiling.tiles_y() - 1;
  if (a.has("tiles")) {
    const auto v = a.numbers("tiles");
    x0 = static_cast<int>(v[0]), y0 = static_cast<int>(v[1]);
    x1 = static_cast<int>(v[2]), y1 = static_cast<int>(v[3]);
  }
  req.set_x0(x0);
  req.set_y0(y0);
  req.set_x1(x1);
  req.set_y1(y1);
  if (a.has("time")) {
    req.mutable_lighting()->set_time(a.text("time"));
    if (a.has("lat")) req.mutable_lighting()->set_latitude_deg(a.number("lat"));
    if (a.has("lon")) req.mutable_lighting()->set_longitude_deg(a.number("lon"));
  } else {
    const auto sun = a.numbers("sun");
    req.mutable_lighting()->mutable_sun()->set_azimuth_deg(sun[0]);
    req.mutable_lighting()->mutable_sun()->set_elevation_deg(sun[1]);
  }
  req.mutable_lighting()->set_sky(terralux::client::skyFromName(a.text("sky")));
  req.mutable_lighting()->set_disable_sky(a.has("no-sky"));
  req.mutable_lighting()->set_disable_sun(a.has("no-sun"));
  req.mutable_lighting()->set_sun_horizon(
      terralux::client::sunHorizonFromName(a.text("sun-horizon")));
  if (a.has("horizon-tolerance"))
    req.mutable_lighting()->set_horizon_tolerance_deg(a.number("horizon-tolerance"));
  if (a.has("interreflection-tolerance"))
    req.mutable_lighting()->set_interreflection_tolerance(a.number("interreflection-tolerance"));
  if (a.has("fill-voids")) {
    req.mutable_lighting()->mutable_void_fill()->set_mode(terralux::v1::VOID_FILL_INTERPOLATE);
    req.mutable_lighting()->mutable_void_fill()->set_max_distance(a.number("fill-voids"));
  }
  int steps = 0;
  if (timelapse) {
    a.required("steps");
    steps = static_cast<int>(a.integer("steps"));
    req.set_steps(steps);
    if (a.has("time"))
      req.set_time_end(a.required("time-end"));
    else if (!a.required("to-azimuth").empty())
      req.set_azimuth_end_deg(a.number("to-azimuth"));
  }
  std::filesystem::create_directories(out);
  std::vector<terralux::client::Mosaic> mosaics;
  for (int s = 0; s <= steps; ++s) mosaics.emplace_back(t.tile_size(), x0, y0, x1, y1, levelW, levelH);
  const int total = (x1 - x0 + 1) * (y1 - y0 + 1) * (steps + 1);
  int received = 0;
  terralux::options::Progress progress("terralux");
  // What adaptive quality chose, per tile of the first step (directions -> tiles).
  std::map<int, int> directions;
  int farSkipped = 0, bounceSkipped = 0;
  auto onTile = [&](const v1::LightmapTile& tile) {
    mosaics[tile.step()].place(tile);
    if (tile.step() == 0) {
      ++directions[tile.quality().directions()];
      farSkipped += tile.quality().far_field_skipped();
      bounceSkipped += tile.quality().interreflection_skipped();
    }
    if (!timelapse) {
      char file[96];
      std::snprintf(file, sizeof file, "tile_L%d_X%d_Y%d.exr", tile.tile().level(), tile.tile().x(),
                    tile.tile().y());
      terralux::client::writeExr((std::filesystem::path(out) / file).string(), tile.width(),
                                 tile.height(), terralux::client::decodeRgb(tile));
    }
    ++received;
    progress.update(std::to_string(received) + "/" + std::to_string(total) + " tiles");
  };
  if (a.has("parallel") && !timelapse) {
    // One call per tile, spread over every replica the target resolves to, retried on
    // another when one fails; each tile delivered once.
    Client::RegionStats stats;
    const grpc::Status status =
        client.fetchRegion(name, level, x0, y0, x1, y1, req.lighting(),
                           static_cast<int>(a.integer("parallel")),
                           static_cast<int>(a.integer("attempts")), onTile, &stats);
    progress.done();
    check(client, status, "GetLightmap");
    std::string replicas;
    for (const auto& [replica, n] : stats.byReplica)
      replicas += (replicas.empty() ? "" : ", ") + ("\"" + replica + "\": " + std::to_string(n));
    std::printf("{\"tiles\": %d, \"retries\": %d, \"replicas\": {%s}}\n", stats.tiles,
                stats.retries, replicas.c_str());
  } else {
    const grpc::Status status = client.streamLightmaps(req, onTile);
    progress.done();
    check(client, status, "StreamLightmaps");
  }
  if (req.lighting().horizon_tolerance_deg() > 0 ||
      req.lighting().interreflection_tolerance() > 0) {
    std::string chosen;
    for (const auto& [d, n] : directions)
      chosen += (chosen.empty() ? "" : ", ") + std::to_string(n) + "x" + std::to_string(d);
    std::fprintf(stderr,
                 "terralux: directions per tile %s (0: no horizon work); far field left out "
                 "on %d, interreflection on %d\n",
                 chosen.c_str(), farSkipped, bounceSkipped);
  }
  for (int s = 0; s <= steps; ++s) {
    char file[64];
    if (timelapse)
      std::snprintf(file, sizeof file, "step_%03d.exr", s);
    else
      std::snprintf(file, sizeof file, "mosaic.exr");
    const auto& m = mosaics[s];
    terralux::client::writeExr((std::filesystem::path(out) / file).string(), m.width(),
                               m.height(), m.rgb());
  }
  std::fprintf(stderr, "terralux: wrote %d tiles to %s\n", received, out.c_str());
  return 0;
}

std::string tilesJson(const v1::TerrainChange& c) {
  std::string out = "[";
  for (const auto& t : c.invalidated()) {
    char one[48];
    std::snprintf(one, sizeof one, "%s[%d,%d,%d]", out.size() > 1 ? "," : "", t.level(), t.x(),
                  t.y());
    out.append(one);
  }
  return out.append("]");
}

std::string changeJson(const v1::TerrainChange& c) {
  char head[320];
  std::snprintf(head, sizeof head,
                "{\"terrain\": \"%s\", \"version\": %llu, \"edit_digest\": \"%016llx\", "
                "\"all_tiles\": %s, \"invalidated\": %d, \"texels_recomputed\": %lld, "
                "\"texels_changed\": %lld, \"seconds\": %.4f, \"tiles\": ",
                c.terrain().c_str(), static_cast<unsigned long long>(c.version()),
                static_cast<unsigned long long>(c.edit_digest()), c.all_tiles() ? "true" : "false",
                c.invalidated_size(), static_cast<long long>(c.texels_recomputed()),
                static_cast<long long>(c.texels_changed()), c.seconds());
  return head + tilesJson(c) + "}";
}

// Sends one edit to every replica (edits are applied by each, not shared): the replicas must
// end at the same version and digest, or the command fails naming them.
int deform(const Args& a) {
  std::vector<std::string> servers;
  std::stringstream list(a.has("servers") ? a.text("servers") : a.required("server"));
  for (std::string s; std::getline(list, s, ',');)
    if (!s.empty()) servers.push_back(s);
  const auto r = a.numbers("rect");
  v1::DeformTerrainRequest req;
  req.set_terrain(a.required("terrain"));
  req.set_x0(static_cast<int>(r[0]));
  req.set_y0(static_cast<int>(r[1]));
  req.set_width(static_cast<int>(r[2]));
  req.set_height(static_cast<int>(r[3]));
  if (a.has("expect-version"))
    req.set_expected_version(static_cast<std::uint64_t>(a.integer("expect-version")));
  const int kinds = a.has("crater") + a.has("set") + a.has("add");
  if (kinds != 1) throw UsageError("give one of --crater, --set and --add");
  if (a.has("crater")) {
    // A bowl inscribed in the rectangle, `depth` deep, with a rim raised 0.3 depth.
    const double depth = a.number("crater");
    req.set_mode(v1::DEFORM_MODE_ADD);
    const double rx = r[2] / 2, ry = r[3] / 2;
    for (int y = 0; y < req.height(); ++y)
      for (int x = 0; x < req.width(); ++x) {
        const double q = std::hypot((x + 0.5 - rx) / rx, (y + 0.5 - ry) / ry);
        req.add_heights(q < 1 ? static_cast<float>(-depth * (1 - q * q) + 0.3 * depth * q * q)
                              : 0.0f);
      }
  } else {
    req.set_mode(a.has("set") ? v1::DEFORM_MODE_SET : v1::DEFORM_MODE_ADD);
    req.add_heights(static_cast<float>(a.number(a.has("set") ? "set" : "add")));
  }
  const terralux::client::Connection connection = terralux::client::connectionFrom(a);
  std::vector<std::pair<std::string, v1::TerrainChange>> done;
  // --timeout over the whole command, every replica together.
  const double timeout = a.has("timeout") ? a.number("timeout") : 120;
  const auto deadline = std::chrono::system_clock::now() +
                        std::chrono::milliseconds(static_cast<long long>(timeout * 1000));
  for (const auto& server : servers) {
    try {
      Client client(server, connection,
                    std::chrono::seconds(static_cast<long long>(std::ceil(timeout))));
      client.setDeadline(deadline);
      client.connect();
      v1::TerrainChange change;
      check(client, client.deformTerrain(req, change), "DeformTerrain on " + server);
      std::printf("{\"server\": \"%s\", \"change\": %s}\n", server.c_str(),
                  changeJson(change).c_str());
      std::fflush(stdout);
      done.emplace_back(server, change);
    } catch (const std::exception& e) {
      // The replicas edited before this one keep the edit: say which, so that the operator
      // can bring the others to the same version.
      std::string edited;
      for (const auto& [s, change] : done)
        edited += (edited.empty() ? "" : ", ") + s + " (now at version " +
                  std::to_string(change.version()) + ")";
      if (edited.empty()) throw;
      throw std::runtime_error(std::string(e.what()) + "; the edit was already applied on " +
                               edited + ", so the replicas now differ");
    }
  }
  for (const auto& [server, change] : done)
    if (change.version() != done.front().second.version() ||
        change.edit_digest() != done.front().second.edit_digest())
      throw std::runtime_error("replicas disagree after the edit: " + done.front().first +
                               " and " + server + " differ in version or digest");
  return 0;
}

int watch(Client& client, const Args& a) {
  v1::WatchTerrainRequest req;
  req.set_terrain(a.required("terrain"));
  if (a.has("since")) req.set_since_version(static_cast<std::uint64_t>(a.integer("since")));
  const long long count = a.has("count") ? a.integer("count") : -1;
  long long seen = 0;
  const grpc::Status s = client.watchTerrain(req, [&](const v1::TerrainChange& c) {
    std::printf("%s\n", changeJson(c).c_str());
    std::fflush(stdout);
    return count < 0 || ++seen < count;
  });
  check(client, s, "WatchTerrain");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // A write past a file-size limit (or a full disk) is an error to report, not a signal.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    const Args a(specs(), argc, argv, 1, 1);
    const std::string command = a.positional().empty() ? "" : a.positional().front();
    if (a.has("help") || command.empty()) {
      std::fputs(
          "usage: terralux --server HOST:PORT info\n"
          "       terralux --server HOST:PORT lightmap --terrain NAME --out DIR\n"
          "                (--sun AZ,EL | --time ISO8601 [--lat DEG --lon DEG])\n"
          "                [--level L] [--tiles X0,Y0,X1,Y1] [--sky MODEL] [--no-sky] [--no-sun]\n"
          "                [--sun-horizon own|interpolated]  (default own)\n"
          "                [--parallel N [--attempts K]]  (N calls at once over all replicas)\n"
          "                [--horizon-tolerance DEG] [--interreflection-tolerance F]\n"
          "                (adaptive quality: per tile, the least work within the tolerance)\n"
          "                [--fill-voids SAMPLES]  (voids lit as filled ground)\n"
          "       terralux --server HOST:PORT timelapse --terrain NAME --out DIR --steps N\n"
          "                (--time T0 --time-end T1 | --sun AZ,EL --to-azimuth AZ)\n"
          "       terralux --servers HOST:PORT[,HOST:PORT...] deform --terrain NAME\n"
          "                --rect X0,Y0,W,H (--crater DEPTH | --set H | --add H)\n"
          "                [--token-file FILE] [--expect-version V]  (every replica in turn)\n"
          "       terralux --server HOST:PORT watch --terrain NAME [--since V] [--count N]\n"
          "       any command: [--tls-ca CA [--tls-cert CERT --tls-key KEY]]\n"
          "                [--connect-timeout S]  (default 10 s to reach the server)\n",
          a.has("help") ? stdout : stderr);
      std::fputs(Options::help(specs()).c_str(), a.has("help") ? stdout : stderr);
      return a.has("help") ? 0 : 2;
    }
    if (command == "deform") return deform(a);
    const double timeout = a.has("timeout") ? a.number("timeout")
                                            : command == "watch" ? 24 * 3600 * 365 : 600;
    Client client(a.required("server"), terralux::client::connectionFrom(a),
                  std::chrono::seconds(static_cast<long long>(std::ceil(timeout))));
    // The whole command within --timeout, however many calls it makes.
    client.setDeadline(std::chrono::system_clock::now() +
                       std::chrono::milliseconds(static_cast<long long>(timeout * 1000)));
    client.connect();
    if (command == "watch") return watch(client, a);
    if (command == "info") return info(client);
    if (command == "lightmap") return lightmap(client, a, false);
    if (command == "timelapse") return lightmap(client, a, true);
    throw std::invalid_argument("unknown command '" + command +
                                "' (known: info, lightmap, timelapse, deform, watch)");
  } catch (const std::invalid_argument& e) {
    return terralux::options::fail("terralux", e.what(), 1);
  } catch (const std::exception& e) {
    return terralux::options::fail("terralux", e.what(), 1);
  }
}
