// terralux: the command-line client of terralux-server.
//   terralux --server ADDR info
//   terralux --server ADDR lightmap --terrain NAME (--sun AZ,EL | --time ISO8601 [--lat DEG
//            --lon DEG]) --out DIR [--level L] [--tiles X0,Y0,X1,Y1] [--sky MODEL] [--no-sky]
//            [--no-sun] [--horizon-tolerance DEG] [--interreflection-tolerance F]
//   terralux --server ADDR timelapse --terrain NAME --time T0 --time-end T1 --steps N --out DIR
//            (or --sun AZ,EL --to-azimuth AZ instead of the times)
//   terralux --servers ADDR[,ADDR...] deform --terrain NAME --rect X0,Y0,W,H
//            (--crater DEPTH | --set H | --add H) [--token-file F] [--expect-version V]
//   terralux --server ADDR watch --terrain NAME [--since V] [--count N]
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <fstream>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "client.h"

namespace {

using terralux::client::Client;
namespace v1 = terralux::v1;

struct Args {
  std::string command;
  std::map<std::string, std::string> values;
  bool has(const std::string& k) const { return values.count(k) > 0; }
  std::string get(const std::string& k, const std::string& fallback = "") const {
    auto it = values.find(k);
    return it == values.end() ? fallback : it->second;
  }
  std::string need(const std::string& k) const {
    if (!has(k)) throw std::invalid_argument("--" + k + " is required");
    return get(k);
  }
};

const std::vector<std::string> kFlags = {"no-sky", "no-sun", "help"};
const std::vector<std::string> kValued = {"server", "terrain",    "sun", "out", "level",
                                          "tiles",  "sky",        "steps", "to-azimuth",
                                          "time",   "time-end",   "lat",   "lon",
                                          "parallel", "attempts", "servers",
                                          "rect",   "crater",   "set",   "add",
                                          "token-file", "expect-version", "since",
                                          "count", "horizon-tolerance",
                                          "interreflection-tolerance"};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string s = argv[i];
    if (s.rfind("--", 0) != 0) {
      if (!a.command.empty()) throw std::invalid_argument("unexpected argument '" + s + "'");
      a.command = s;
      continue;
    }
    s = s.substr(2);
    if (std::find(kFlags.begin(), kFlags.end(), s) != kFlags.end()) {
      a.values[s] = "";
    } else if (std::find(kValued.begin(), kValued.end(), s) != kValued.end()) {
      if (i + 1 >= argc) throw std::invalid_argument("--" + s + " needs a value");
      a.values[s] = argv[++i];
    } else {
      throw std::invalid_argument("unknown option --" + s);
    }
  }
  return a;
}

std::vector<double> numbers(const std::string& option, const std::string& text, std::size_t n) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::invalid_argument("--" + option + ": '" + item + "' is not a number");
    }
  }
  if (out.size() != n)
    throw std::invalid_argument("--" + option + " needs " + std::to_string(n) + " numbers");
  return out;
}

void check(const grpc::Status& s, const std::string& what) {
  if (!s.ok())
    throw std::runtime_error(what + ": " + s.error_message() + " (gRPC code " +
                             std::to_string(static_cast<int>(s.error_code())) + ")");
}

int info(Client& client) {
  std::vector<v1::TerrainInfo> terrains;
  check(client.listTerrains(terrains), "ListTerrains");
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
  const std::string name = a.need("terrain"), out = a.need("out");
  v1::TerrainInfo t;
  check(client.getTerrain(name, t), "GetTerrain");
  v1::StreamLightmapsRequest req;
  req.set_terrain(name);
  const int level = a.has("level") ? std::stoi(a.get("level")) : 0;
  req.set_level(level);
  const int scale = 1 << level;
  const int levelW = (t.width() - 1) / scale + 1, levelH = (t.height() - 1) / scale + 1;
  const int tilesX = std::max(1, (levelW - 1 + t.tile_size() - 1) / t.tile_size());
  const int tilesY = std::max(1, (levelH - 1 + t.tile_size() - 1) / t.tile_size());
  int x0 = 0, y0 = 0, x1 = tilesX - 1, y1 = tilesY - 1;
  if (a.has("tiles")) {
    const auto v = numbers("tiles", a.get("tiles"), 4);
    x0 = static_cast<int>(v[0]), y0 = static_cast<int>(v[1]);
    x1 = static_cast<int>(v[2]), y1 = static_cast<int>(v[3]);
  }
  req.set_x0(x0);
  req.set_y0(y0);
  req.set_x1(x1);
  req.set_y1(y1);
  if (a.has("time")) {
    req.mutable_lighting()->set_time(a.get("time"));
    if (a.has("lat")) req.mutable_lighting()->set_latitude_deg(numbers("lat", a.get("lat"), 1)[0]);
    if (a.has("lon")) req.mutable_lighting()->set_longitude_deg(numbers("lon", a.get("lon"), 1)[0]);
  } else {
    const auto sun = numbers("sun", a.need("sun"), 2);
    req.mutable_lighting()->mutable_sun()->set_azimuth_deg(sun[0]);
    req.mutable_lighting()->mutable_sun()->set_elevation_deg(sun[1]);
  }
  const std::string sky = a.get("sky", "clear");
  if (sky == "uniform") req.mutable_lighting()->set_sky(v1::SKY_MODEL_UNIFORM);
  else if (sky == "overcast") req.mutable_lighting()->set_sky(v1::SKY_MODEL_OVERCAST);
  else if (sky == "clear") req.mutable_lighting()->set_sky(v1::SKY_MODEL_CLEAR);
  else throw std::invalid_argument("--sky: uniform, overcast or clear");
  req.mutable_lighting()->set_disable_sky(a.has("no-sky"));
  req.mutable_lighting()->set_disable_sun(a.has("no-sun"));
  if (a.has("horizon-tolerance"))
    req.mutable_lighting()->set_horizon_tolerance_deg(
        numbers("horizon-tolerance", a.get("horizon-tolerance"), 1)[0]);
  if (a.has("interreflection-tolerance"))
    req.mutable_lighting()->set_interreflection_tolerance(
        numbers("interreflection-tolerance", a.get("interreflection-tolerance"), 1)[0]);
  int steps = 0;
  if (timelapse) {
    steps = std::stoi(a.need("steps"));
    req.set_steps(steps);
    if (a.has("time"))
      req.set_time_end(a.need("time-end"));
    else
      req.set_azimuth_end_deg(numbers("to-azimuth", a.need("to-azimuth"), 1)[0]);
  }
  std::filesystem::create_directories(out);
  std::vector<terralux::client::Mosaic> mosaics;
  for (int s = 0; s <= steps; ++s) mosaics.emplace_back(t.tile_size(), x0, y0, x1, y1, levelW, levelH);
  const int total = (x1 - x0 + 1) * (y1 - y0 + 1) * (steps + 1);
  int received = 0;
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
    std::fprintf(stderr, "\rterralux: %d/%d tiles", received, total);
  };
  if (a.has("parallel") && !timelapse) {
    // One call per tile, spread over every replica the target resolves to, retried on
    // another when one fails; each tile delivered once.
    Client::RegionStats stats;
    const grpc::Status status =
        client.fetchRegion(name, level, x0, y0, x1, y1, req.lighting(), std::stoi(a.get("parallel")),
                           a.has("attempts") ? std::stoi(a.get("attempts")) : 5, onTile, &stats);
    std::fprintf(stderr, "\n");
    check(status, "GetLightmap");
    std::string replicas;
    for (const auto& [replica, n] : stats.byReplica)
      replicas += (replicas.empty() ? "" : ", ") + ("\"" + replica + "\": " + std::to_string(n));
    std::printf("{\"tiles\": %d, \"retries\": %d, \"replicas\": {%s}}\n", stats.tiles,
                stats.retries, replicas.c_str());
  } else {
    const grpc::Status status = client.streamLightmaps(req, onTile);
    std::fprintf(stderr, "\n");
    check(status, "StreamLightmaps");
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

std::string readToken(const Args& a) {
  if (!a.has("token-file")) return "";
  std::ifstream in(a.get("token-file"));
  if (!in) throw std::invalid_argument("--token-file: cannot read " + a.get("token-file"));
  std::string token;
  std::getline(in, token);
  while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
  return token;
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
  std::stringstream list(a.has("servers") ? a.get("servers") : a.need("server"));
  for (std::string s; std::getline(list, s, ',');)
    if (!s.empty()) servers.push_back(s);
  const auto r = numbers("rect", a.need("rect"), 4);
  v1::DeformTerrainRequest req;
  req.set_terrain(a.need("terrain"));
  req.set_x0(static_cast<int>(r[0]));
  req.set_y0(static_cast<int>(r[1]));
  req.set_width(static_cast<int>(r[2]));
  req.set_height(static_cast<int>(r[3]));
  if (a.has("expect-version")) req.set_expected_version(std::stoull(a.get("expect-version")));
  const int kinds = a.has("crater") + a.has("set") + a.has("add");
  if (kinds != 1) throw std::invalid_argument("give one of --crater, --set and --add");
  if (a.has("crater")) {
    // A bowl inscribed in the rectangle, `depth` deep, with a rim raised 0.3 depth.
    const double depth = numbers("crater", a.get("crater"), 1)[0];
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
    req.add_heights(static_cast<float>(numbers(a.has("set") ? "set" : "add",
                                               a.get(a.has("set") ? "set" : "add"), 1)[0]));
  }
  const std::string token = readToken(a);
  std::vector<std::pair<std::string, v1::TerrainChange>> done;
  for (const auto& server : servers) {
    Client client(server, std::chrono::seconds(120));
    v1::TerrainChange change;
    check(client.deformTerrain(req, change, token), "DeformTerrain on " + server);
    std::printf("{\"server\": \"%s\", \"change\": %s}\n", server.c_str(),
                changeJson(change).c_str());
    done.emplace_back(server, change);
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
  req.set_terrain(a.need("terrain"));
  if (a.has("since")) req.set_since_version(std::stoull(a.get("since")));
  const long count = a.has("count") ? std::stol(a.get("count")) : -1;
  long seen = 0;
  const grpc::Status s = client.watchTerrain(req, [&](const v1::TerrainChange& c) {
    std::printf("%s\n", changeJson(c).c_str());
    std::fflush(stdout);
    return count < 0 || ++seen < count;
  });
  check(s, "WatchTerrain");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args a = parse(argc, argv);
    if (a.has("help") || a.command.empty()) {
      std::fputs(
          "usage: terralux --server HOST:PORT info\n"
          "       terralux --server HOST:PORT lightmap --terrain NAME --out DIR\n"
          "                (--sun AZ,EL | --time ISO8601 [--lat DEG --lon DEG])\n"
          "                [--level L] [--tiles X0,Y0,X1,Y1] [--sky MODEL] [--no-sky] [--no-sun]\n"
          "                [--parallel N [--attempts K]]  (N calls at once over all replicas)\n"
          "                [--horizon-tolerance DEG] [--interreflection-tolerance F]\n"
          "                (adaptive quality: per tile, the least work within the tolerance)\n"
          "       terralux --server HOST:PORT timelapse --terrain NAME --out DIR --steps N\n"
          "                (--time T0 --time-end T1 | --sun AZ,EL --to-azimuth AZ)\n"
          "       terralux --servers HOST:PORT[,HOST:PORT...] deform --terrain NAME\n"
          "                --rect X0,Y0,W,H (--crater DEPTH | --set H | --add H)\n"
          "                [--token-file FILE] [--expect-version V]  (every replica in turn)\n"
          "       terralux --server HOST:PORT watch --terrain NAME [--since V] [--count N]\n",
          a.command.empty() && !a.has("help") ? stderr : stdout);
      return a.has("help") ? 0 : 2;
    }
    if (a.command == "deform") return deform(a);
    Client client(a.need("server"), a.command == "watch" ? std::chrono::seconds(24 * 3600)
                                                         : std::chrono::seconds(600));
    if (a.command == "watch") return watch(client, a);
    if (a.command == "info") return info(client);
    if (a.command == "lightmap") return lightmap(client, a, false);
    if (a.command == "timelapse") return lightmap(client, a, true);
    throw std::invalid_argument("unknown command '" + a.command +
                                "' (known: info, lightmap, timelapse, deform, watch)");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "terralux: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "terralux: error: %s\n", e.what());
    return 1;
  }
}
