// A load generator for terralux-server: it holds open streams,
// floods the server with unary calls from one client, times another client's calls meanwhile,
// and samples the server's threads and memory from /proc. Driven by bench/service_load.sh,
// which starts the server and writes the figures down (docs/service.md, "Measured under
// load"). One JSON line on stdout per phase.
//
//   service_load --target 127.0.0.1:P [--other [::1]:P] --server-pid PID --terrain NAME
//                [--streams N] [--calls N --probes N] [--tolerance-requests N --cache-dir DIR]
//
// The server tells clients apart by peer address without the port, so the flood comes from
// 127.0.0.1 and the other client from [::1] (the script's server listens on [::]).
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "client.h"
#include "options.h"
#include "terralux/v1/terralux.grpc.pb.h"

namespace {

using namespace terralux;
using Clock = std::chrono::steady_clock;
using options::Option;
using options::Options;

const std::vector<Option>& specs() {
  static const std::vector<Option> s = {
      Option("target", "HOST:PORT", "the server, as the loading client reaches it"),
      Option("other", "HOST:PORT", "the server as another client reaches it (another address)"),
      Option("server-pid", "PID", "the server's process, for its threads and memory")
          .integer(1, 1 << 30),
      Option("terrain", "NAME", "terrain to ask for").byDefault("dem"),
      Option("tiles", "N", "tiles per side of level 0 to spread calls over").integer(1, 64)
          .byDefault(4),
      Option("streams", "N", "StreamLightmaps calls to hold open (each reads one tile, then stops)")
          .integer(0, 4096).byDefault(0),
      Option("calls", "N", "unary GetLightmap calls the loading client starts at once")
          .integer(0, 100000).byDefault(0),
      Option("reissue", "", "start another call whenever one ends (refused ones too): --calls "
                            "stay in flight, as a client that retries at once"),
      Option("deadline", "S", "deadline of each of those calls").number(0, 600, true).byDefault(120),
      Option("probes", "N", "with --other: its GetLightmap calls, one after another, during the flood")
          .integer(1, 10000).byDefault(100),
      Option("hold", "S", "seconds to hold the streams open before sampling").number(0, 600)
          .byDefault(1),
      Option("tolerance-requests", "N", "GetLightmap calls at --tolerance, each after an "
                                        "ordinary one, one at a time")
          .integer(0, 10000).byDefault(0),
      Option("tolerance", "DEG", "horizon_tolerance_deg of those calls").number(0, 45, true)
          .byDefault(0.01),
      Option("cache-dir", "DIR", "the server's --cache-dir, whose size is reported"),
      Option("help", "", "show this help"),
  };
  return s;
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// "Threads:" and "VmRSS:"/"VmHWM:" (KiB) of a process.
struct ProcessSample {
  long threads = -1, rssKiB = -1, peakKiB = -1;
};
ProcessSample sample(long pid) {
  ProcessSample s;
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  for (std::string line; std::getline(in, line);) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    key = line.substr(0, colon);
    const long v = std::atol(line.c_str() + colon + 1);
    if (key == "Threads") s.threads = v;
    if (key == "VmRSS") s.rssKiB = v;
    if (key == "VmHWM") s.peakKiB = v;
  }
  return s;
}

std::uintmax_t folderBytes(const std::string& dir) {
  std::uintmax_t total = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file(ec)) total += e.file_size(ec);
  return total;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

std::unique_ptr<v1::Terralux::Stub> stub(const std::string& target, int channel) {
  return client::stubOnOwnChannel(target, channel);
}

v1::LightingParameters lighting(double azimuth) {
  v1::LightingParameters l;
  l.mutable_sun()->set_azimuth_deg(azimuth);
  l.mutable_sun()->set_elevation_deg(35);
  return l;
}

v1::GetLightmapRequest tileRequest(const Options& o, int i) {
  const int n = static_cast<int>(o.integer("tiles"));
  v1::GetLightmapRequest r;
  r.set_terrain(o.text("terrain"));
  r.mutable_tile()->set_x(i % n);
  r.mutable_tile()->set_y((i / n) % n);
  *r.mutable_lighting() = lighting(100 + i % 7);
  return r;
}

// One stream held open: it reads its first tile (so the server has surely started it) and
// then nothing, as a client that stopped reading.
class HeldStream final : public grpc::ClientReadReactor<v1::LightmapTile> {
 public:
  HeldStream(v1::Terralux::Stub& stub, const v1::StreamLightmapsRequest& request) {
    stub.async()->StreamLightmaps(&context_, &request, this);
    StartRead(&tile_);
    StartCall();
  }
  void OnReadDone(bool ok) override { mark(ok ? kReading : kEnded); }
  void OnDone(const grpc::Status&) override { mark(kDone); }
  void cancel() { context_.TryCancel(); }
  bool started() {
    std::lock_guard lock(mutex_);
    return state_ != kWaiting;
  }
  bool gotTile() {
    std::lock_guard lock(mutex_);
    return gotTile_;
  }
  void waitDone() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return state_ == kDone; });
  }

 private:
  enum State { kWaiting, kReading, kEnded, kDone };
  void mark(State s) {
    std::lock_guard lock(mutex_);
    if (s == kReading) gotTile_ = true;
    state_ = std::max(state_, s);
    changed_.notify_all();
  }
  grpc::ClientContext context_;
  v1::LightmapTile tile_;
  std::mutex mutex_;
  std::condition_variable changed_;
  State state_ = kWaiting;
  bool gotTile_ = false;
};

// `calls` GetLightmap calls from one client, started at once; with --reissue each one that
// ends starts another, until stop(). stop() cancels those still in flight: their callers go.
class Flood {
 public:
  Flood(v1::Terralux::Stub& stub, const Options& o, int calls)
      : stub_(stub), options_(o), reissue_(o.has("reissue")),
        deadline_(std::chrono::duration_cast<std::chrono::milliseconds>(
            std::chrono::duration<double>(o.number("deadline")))) {
    for (int i = 0; i < calls; ++i) start(i);
  }
  void stop() {
    std::unique_lock lock(mutex_);
    stopping_ = true;
    for (auto& [id, call] : live_) call->context.TryCancel();
    ended_.wait(lock, [&] { return live_.empty(); });
  }
  std::map<int, long> codes() {
    std::lock_guard lock(mutex_);
    return codes_;
  }

 private:
  struct Call {
    grpc::ClientContext context;
    v1::GetLightmapRequest request;
    v1::LightmapTile reply;
  };
  void start(int i) {
    auto call = std::make_unique<Call>();
    call->request = tileRequest(options_, i);
    call->context.set_deadline(std::chrono::system_clock::now() + deadline_);
    Call* c = call.get();
    int id = 0;
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      id = next_++;
      live_[id] = std::move(call);
    }
    stub_.async()->GetLightmap(&c->context, &c->request, &c->reply, [this, id](grpc::Status s) {
      bool again = false;
      {
        std::lock_guard lock(mutex_);
        ++codes_[s.error_code()];
        live_.erase(id);
        again = reissue_ && !stopping_;
        ended_.notify_all();
      }
      if (again) start(id);
    });
  }
  v1::Terralux::Stub& stub_;
  const Options& options_;
  const bool reissue_;
  const std::chrono::milliseconds deadline_;
  std::mutex mutex_;
  std::condition_variable ended_;
  std::map<int, std::unique_ptr<Call>> live_;  // guarded by mutex_
  std::map<int, long> codes_;                  // guarded by mutex_: status code -> calls
  int next_ = 0;           // guarded by mutex_
  bool stopping_ = false;  // guarded by mutex_
};

std::string codesJson(const std::map<int, long>& codes) {
  std::string out = "{";
  for (const auto& [code, n] : codes)
    out += (out.size() > 1 ? ", \"" : "\"") + std::to_string(code) + "\": " + std::to_string(n);
  return out + "}";
}

int run(const Options& o) {
  const long pid = o.integer("server-pid");
  const std::string target = o.required("target");
  // Streams over 4 channels, as the flood test does.
  std::vector<std::unique_ptr<v1::Terralux::Stub>> streamStubs;
  for (int c = 0; c < 4; ++c) streamStubs.push_back(stub(target, c));
  v1::StreamLightmapsRequest streamRequest;
  streamRequest.set_terrain(o.text("terrain"));
  streamRequest.set_x1(static_cast<int>(o.integer("tiles")) - 1);
  streamRequest.set_y1(static_cast<int>(o.integer("tiles")) - 1);
  streamRequest.set_steps(20);
  streamRequest.set_azimuth_end_deg(300);
  *streamRequest.mutable_lighting() = lighting(90);

  const int streams = static_cast<int>(o.integer("streams"));
  std::vector<std::unique_ptr<HeldStream>> held;
  const auto t0 = Clock::now();
  for (int i = 0; i < streams; ++i)
    held.push_back(std::make_unique<HeldStream>(*streamStubs[i % 4], streamRequest));
  // Until every stream has its first tile or has ended (refused), at most 120 s.
  while (msSince(t0) < 120e3 &&
         !std::all_of(held.begin(), held.end(), [](auto& s) { return s->started(); }))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const long reading = std::count_if(held.begin(), held.end(), [](auto& s) { return s->gotTile(); });
  std::this_thread::sleep_for(std::chrono::duration<double>(o.number("hold")));
  const ProcessSample atStreams = sample(pid);
  if (streams > 0)
    std::printf("{\"phase\": \"streams\", \"streams\": %d, \"reading\": %ld, \"open_ms\": %.0f, "
              "\"threads\": %ld, \"rss_mib\": %.1f, \"peak_rss_mib\": %.1f}\n",
              streams, reading, msSince(t0), atStreams.threads, atStreams.rssKiB / 1024.0,
              atStreams.peakKiB / 1024.0);
  std::fflush(stdout);

  if (o.has("other")) {  // with --calls 0: the other client's latency on a quiet server
    auto flooder = stub(target, 10);
    Flood flood(*flooder, o, static_cast<int>(o.integer("calls")));
    if (o.integer("calls") > 0) std::this_thread::sleep_for(std::chrono::seconds(1));
    // The other client, one call after another, while the flood goes on; threads sampled.
    auto other = stub(o.required("other"), 11);
    std::vector<double> ms;
    long failed = 0, maxThreads = sample(pid).threads;
    for (int i = 0; i < o.integer("probes"); ++i) {
      grpc::ClientContext context;
      context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
      v1::LightmapTile tile;
      const auto t = Clock::now();
      const grpc::Status s = other->GetLightmap(&context, tileRequest(o, 1000 + i), &tile);
      ms.push_back(msSince(t));
      if (!s.ok() && failed++ == 0)
        std::fprintf(stderr, "service_load: the other client's call failed: %d %s\n",
                     s.error_code(), s.error_message().c_str());
      maxThreads = std::max(maxThreads, sample(pid).threads);
    }
    flood.stop();
    const ProcessSample after = sample(pid);
    std::printf("{\"phase\": \"flood\", \"calls\": %lld, \"reissue\": %d, \"streams\": %d, "
                "\"other_p50_ms\": %.1f, \"other_p99_ms\": %.1f, \"other_max_ms\": %.1f, "
                "\"other_failed\": %ld, \"max_threads\": %ld, \"peak_rss_mib\": %.1f, "
                "\"flood_codes\": %s}\n",
                o.integer("calls"), int(o.has("reissue")), streams, percentile(ms, 0.5), percentile(ms, 0.99),
                percentile(ms, 1.0), failed, maxThreads, after.peakKiB / 1024.0,
                codesJson(flood.codes()).c_str());
    std::fflush(stdout);
  }

  for (auto& s : held) s->cancel();
  for (auto& s : held) s->waitDone();

  if (o.integer("tolerance-requests") > 0) {
    auto client = stub(target, 20);
    std::uintmax_t most = 0;
    std::vector<double> ms;
    long failed = 0;
    for (int i = 0; i < o.integer("tolerance-requests"); ++i)
      for (const bool tiny : {false, true}) {
        v1::GetLightmapRequest r = tileRequest(o, i);
        // Both levels, as an adversary would vary them (level 1 has half the tiles a side).
        const int level = i % 2, n = std::max(1, static_cast<int>(o.integer("tiles")) >> level);
        r.mutable_tile()->set_level(level);
        r.mutable_tile()->set_x(i % n);
        r.mutable_tile()->set_y((i / n) % n);
        if (tiny) r.mutable_lighting()->set_horizon_tolerance_deg(o.number("tolerance"));
        grpc::ClientContext context;
        context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
        v1::LightmapTile tile;
        const auto t = Clock::now();
        const grpc::Status s = client->GetLightmap(&context, r, &tile);
        if (tiny) ms.push_back(msSince(t));
        failed += !s.ok();
        if (o.has("cache-dir")) most = std::max(most, folderBytes(o.required("cache-dir")));
      }
    const ProcessSample after = sample(pid);
    std::printf("{\"phase\": \"tolerance\", \"requests\": %lld, \"tolerance_deg\": %g, "
                "\"failed\": %ld, \"p50_ms\": %.0f, \"max_ms\": %.0f, \"cache_dir_max_mib\": %.1f, "
                "\"cache_dir_end_mib\": %.1f, \"peak_rss_mib\": %.1f}\n",
                o.integer("tolerance-requests"), o.number("tolerance"), failed, percentile(ms, 0.5),
                percentile(ms, 1.0), most / 1048576.0,
                o.has("cache-dir") ? folderBytes(o.required("cache-dir")) / 1048576.0 : 0.0,
                after.peakKiB / 1024.0);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o(specs(), argc, argv, 1);
    if (o.has("help")) {
      std::printf("usage: service_load [options]\n%s", Options::help(specs()).c_str());
      return 0;
    }
    return run(o);
  } catch (const options::UsageError& e) {
    return options::fail("service_load", e.what(), 2);
  } catch (const std::exception& e) {
    return options::fail("service_load", e.what(), 1);
  }
}
