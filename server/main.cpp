// terralux-server: serves lit terrain tiles over gRPC (terralux.v1.Terralux), with health
// checking and server reflection. See docs/service.md.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <csignal>
#include <cctype>
#include <sstream>
#include <fstream>
#include <cstdio>
#include <functional>
#include <mutex>
#include <random>
#include <thread>

#include <unistd.h>

#include "engine/terrain_generator.h"
#include "service/listener.h"
#include "service/redis_leases.h"
#include "service/terrain_loads.h"
#include "service/tile_service.h"
#include "service/unparseable_requests.h"
#include "common/options.h"

namespace {

using namespace terralux;
using options::Option;
using options::Options;
using options::UsageError;
using options::maxThreads;

// Every option, with its range: all are checked before a terrain is read or a thread started.
const std::vector<Option>& specs() {
  static const std::vector<Option> s = {
      Option("listen", "HOST:PORT", "address to listen on (port 0 picks one)")
          .byDefault("127.0.0.1:50051"),
      Option("terrain", "NAME=PATH", "serve a GDAL raster under NAME; none: the demo").repeatable(),
      Option("workers", "N", "worker threads for tiles, 0 = all cores")
          .integer(0, maxThreads()).byDefault(0),
      Option("cache-mb", "M", "budget of the horizon cache in MiB").integer(1, 1 << 22).byDefault(1024),
      Option("cache-dir", "DIR", "keep horizons on disk here, across restarts (default: none)"),
      Option("cache-dir-mb", "M", "budget of --cache-dir in MiB, least recently used files out first; "
                                  "0 = no bound")
          .integer(0, 1 << 24).byDefault(4096),
      Option("redis", "HOST:PORT", "replicas sharing --cache-dir compute each cold tile once: "
                                   "leases and the cache's index in this Redis"),
      Option("redis-lease-ms", "MS", "with --redis, how long a replica's lease on a tile outlives "
                                     "it (renewed while it computes)")
          .integer(100, 600000).byDefault(5000),
      Option("tile-size", "T", "texels per tile side").integer(16, 4096).byDefault(service::TerrainOptions{}.tile_size),
      Option("directions", "D", "horizon directions")
          .integer(4, 1024).byDefault(service::TerrainOptions{}.directions)
          .note("at least 4 directions"),
      Option("horizon-method", "NAME", "how horizons are computed: an exact method of the engine")
          .choice("horizon method", exactHorizonMethodNames()).byDefault("sweep"),
      Option("in-memory-mb", "M", "rasters with more heights than this (MiB) are served windowed: "
                                  "read a tile at a time, far field from coarse levels")
          .integer(0, 1 << 22).byDefault(512),
      Option("whole-read-mb", "M", "windowed rasters of at most this many MiB of heights read "
                                   "every sample for their coarse levels before serving; larger "
                                   "ones use their overviews or one sample in 2^L, and serve "
                                   "within seconds")
          .integer(0, 1 << 24).byDefault(64),
      Option("apron", "N", "windowed terrains: near-field samples around a tile")
          .integer(17, 4096).byDefault(service::TerrainOptions{}.apron),
      Option("auth-token-file", "FILE", "mutating calls (ClearCache, DeformTerrain) need this "
                                        "bearer token (at least 16 characters)"),
      Option("allow-open-mutations", "", "without --auth-token-file, let anyone who reaches the "
                                         "server call ClearCache and DeformTerrain (refused otherwise)"),
      Option("tls-cert", "FILE", "serve TLS with this PEM certificate chain (with --tls-key)"),
      Option("tls-key", "FILE", "the PEM private key of --tls-cert"),
      Option("tls-client-ca", "FILE", "with TLS, require client certificates signed by this CA"),
      Option("replica-name", "NAME", "this server's name in every tile's stats (default: host name)"),
      Option("max-stream-tiles", "N", "tiles (region x steps) per StreamLightmaps call")
          .integer(1, 1 << 20).byDefault(service::ServiceLimits{}.max_stream_tiles),
      Option("max-streams-per-client", "N", "streams one client (peer address) may have open at once")
          .integer(1, 1 << 16).byDefault(service::ServiceLimits{}.max_streams_per_client),
      Option("max-unary-per-client", "N", "calls that run on a worker (GetLightmap, "
                                          "GetHorizonTile, GetElevationTile, GetSkyTable) one "
                                          "client (peer address) may have in progress at once")
          .integer(1, 1 << 16).byDefault(service::ServiceLimits{}.max_unary_per_client),
      Option("memory-budget-mb", "M", "memory that calls in progress may hold together (replies "
                                      "being made or waiting for slow readers), every client's; "
                                      "calls past it are refused")
          .integer(16, 1 << 22).byDefault(static_cast<std::int64_t>(service::ServiceLimits{}.memory_budget_bytes >> 20)),
      Option("max-connections", "N", "connections open at once, at most (default: as many as "
                                     "the descriptor limit leaves room for); more are closed "
                                     "at once")
          .integer(1, 1 << 24),
      Option("idle-timeout", "S", "a connection that has sent nothing (no HTTP/2 preface) for S "
                                  "seconds is closed, and one with no calls for 6 S")
          .integer(1, 3600).byDefault(5),
      Option("help", "", "show this help"),
  };
  return s;
}

// A whole file (a token, a key, a certificate), or a usage error naming it. A FIFO or a
// device there is refused, not waited on.
std::string readFile(const std::string& option, const std::string& path) {
  return options::readRegularFile(option, path);
}

// Plaintext, or TLS (optionally requiring client certificates) when --tls-cert is given.
std::shared_ptr<grpc::ServerCredentials> credentials(const Options& o) {
  if (!o.has("tls-cert") && !o.has("tls-key")) return grpc::InsecureServerCredentials();
  if (!o.has("tls-cert") || !o.has("tls-key"))
    throw UsageError("--tls-cert and --tls-key go together");
  grpc::SslServerCredentialsOptions ssl(o.has("tls-client-ca")
                                            ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
                                            : GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  auto pem = [&](const char* option, const char* kind) {
    std::string text = readFile(option, o.required(option));
    options::requirePem(option, o.required(option), text, kind);
    return text;
  };
  if (o.has("tls-client-ca")) ssl.pem_root_certs = pem("tls-client-ca", "CERTIFICATE");
  ssl.pem_key_cert_pairs.push_back(
      {pem("tls-key", "PRIVATE KEY"), pem("tls-cert", "CERTIFICATE")});
  return grpc::SslServerCredentials(ssl);
}

// SIGTERM and SIGINT from the first moment: while terrains load (a huge raster can take
// minutes) a signal ends the process at once, as nothing is served yet and nothing is
// half-written (cache files are renamed into place); once serving, it calls the shutdown
// given to serving(). The signals are blocked in every thread (main() does so before any
// thread starts), and this one thread takes them with sigwait.
class SignalWatcher {
 public:
  SignalWatcher() : thread_([this] { watch(); }) {}
  SignalWatcher(const SignalWatcher&) = delete;
  SignalWatcher& operator=(const SignalWatcher&) = delete;
  ~SignalWatcher() { join(); }

  void serving(std::function<void(int)> shutdown) {
    std::lock_guard lock(mutex_);
    shutdown_ = std::move(shutdown);
  }
  // Waits for the shutdown a signal started; without one (an early return), stops watching.
  void join() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard lock(mutex_);
      if (!signalled_) {
        done_ = true;
        pthread_kill(thread_.native_handle(), SIGTERM);  // wakes sigwait; done_ says why
      }
    }
    thread_.join();
  }

 private:
  void watch() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGINT);
    int sig = 0;
    sigwait(&set, &sig);
    std::function<void(int)> shutdown;
    {
      std::lock_guard lock(mutex_);
      if (done_) return;
      signalled_ = true;
      if (!shutdown_) {
        std::fprintf(stderr, "terralux-server: signal %d during start-up, exiting\n", sig);
        std::fflush(stderr);
        std::_Exit(0);
      }
      shutdown = shutdown_;
    }
    shutdown(sig);
  }

  std::mutex mutex_;
  std::function<void(int)> shutdown_;  // guarded by mutex_
  bool signalled_ = false, done_ = false;  // guarded by mutex_
  std::thread thread_;
};

int run(const Options& o) {
  SignalWatcher signals;
  // Bound first: a port in use is said before minutes of loading terrains, not after.
  service::Listener listener(o.text("listen"));
  service::TerrainOptions terrainOptions;
  terrainOptions.tile_size = static_cast<int>(o.integer("tile-size"));
  terrainOptions.directions = static_cast<int>(o.integer("directions"));
  terrainOptions.apron = static_cast<int>(o.integer("apron"));
  terrainOptions.whole_read_cells = o.integer("whole-read-mb") * (std::int64_t{1} << 20) /
                                    static_cast<std::int64_t>(sizeof(float));
  const std::size_t inMemoryMb = static_cast<std::size_t>(o.integer("in-memory-mb"));
  const int workers = static_cast<int>(o.integer("workers"));
  const std::size_t cacheMb = static_cast<std::size_t>(o.integer("cache-mb"));
  service::ServiceLimits limits;
  limits.max_stream_tiles = static_cast<int>(o.integer("max-stream-tiles"));
  limits.max_streams_per_client = static_cast<int>(o.integer("max-streams-per-client"));
  limits.max_unary_per_client = static_cast<int>(o.integer("max-unary-per-client"));
  limits.memory_budget_bytes = static_cast<std::size_t>(o.integer("memory-budget-mb")) << 20;
  char hostName[256] = "terralux";
  gethostname(hostName, sizeof hostName - 1);
  limits.replica = o.text("replica-name", hostName);
  if (o.has("auth-token-file")) {
    std::string token = readFile("auth-token-file", o.required("auth-token-file"));
    // The token is the file's text without the spaces and newline around it.
    while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
    token.erase(0, token.find_first_not_of(" \t\r\n"));
    if (token.size() < 16) throw UsageError("--auth-token-file: the token must have at least 16 characters");
    limits.auth_token = token;
  }
  limits.open_mutations = o.has("allow-open-mutations");
  if (limits.open_mutations && !limits.auth_token.empty())
    throw UsageError("--allow-open-mutations and --auth-token-file exclude each other");
  std::unique_ptr<service::RedisLeases> leases;
  if (o.has("redis")) {
    if (!o.has("cache-dir"))
      throw UsageError("--redis needs --cache-dir: the horizons are shared through it");
    const std::chrono::milliseconds leaseMs(o.integer("redis-lease-ms"));
    try {
      // Name, pid and a random word: containers all run as pid 1, and two replicas given one
      // name must still not renew or release each other's leases.
      const std::string holder = limits.replica + ":" + std::to_string(getpid()) + ":" +
                                 std::to_string(std::random_device{}());
      leases = std::make_unique<service::RedisLeases>(o.required("redis"), holder, leaseMs);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    // Unreachable is not fatal: tiles are computed locally until it answers.
    if (leases->reachable())
      std::fprintf(stderr, "terralux-server: sharing work through redis %s, leases of %lld ms\n",
                   o.required("redis").c_str(), static_cast<long long>(leaseMs.count()));
  }

  const auto registry = std::make_shared<service::TerrainRegistry>();
  // Each terrain loads on a thread of its own: one that cannot be read is reported and left
  // out, one that hangs is waited for at most 2 s once another has loaded. Only when every one
  // fails does the server refuse to start.
  service::LoadOptions loadOptions;
  loadOptions.terrain = terrainOptions;
  loadOptions.in_memory_bytes = inMemoryMb << 20;
  try {
    service::TerrainLoads::check(o.all("terrain"));  // malformed or twice: before any load
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  // What else can be wrong is found before the loads start: their threads may outlive an
  // early return (a load that hangs), and nothing may unwind under them.
  const std::shared_ptr<grpc::ServerCredentials> serverCredentials = credentials(o);
  std::unique_ptr<service::DiskCache> disk;
  if (o.has("cache-dir"))
    disk = std::make_unique<service::DiskCache>(
        o.required("cache-dir"), static_cast<std::uintmax_t>(o.integer("cache-dir-mb")) << 20);
  service::TerrainLoads loads(registry, o.all("terrain"), loadOptions);
  const service::TerrainLoads::Counts loaded = loads.waitToServe(std::chrono::seconds(2));
  if (loaded.failed > 0 && loaded.loaded == 0)
    throw geo::RasterError("none of the " + std::to_string(loaded.failed) +
                           " terrains could be read");
  if (o.all("terrain").empty())
    registry->add(service::makeDemoTerrain("demo", TerrainSpec{}, terrainOptions));

  ThreadPool compute(workers);
  service::GeometryCache cache(cacheMb << 20, compute, disk.get(), o.text("horizon-method"),
                               leases.get());
  service::WorkerPool pool(workers, 1024);
  service::TileService tiles(*registry, cache, pool, limits);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  // Connections come from our own listener (listener.h), which keeps descriptors below the
  // cap; silent and idle ones are closed by gRPC within seconds, so that they free theirs.
  const int idleMs = static_cast<int>(o.integer("idle-timeout")) * 1000;
  builder.AddChannelArgument(GRPC_ARG_SERVER_HANDSHAKE_TIMEOUT_MS, idleMs);
  builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_IDLE_MS, 6 * idleMs);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, 60000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 20000);
  auto acceptor = builder.experimental().AddExternalConnectionAcceptor(
      grpc::ServerBuilder::experimental_type::ExternalConnectionType::FROM_FD, serverCredentials);
  builder.RegisterService(&tiles);
  builder.SetMaxSendMessageSize(64 << 20);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(service::unparseableRequests(tiles.requestLog()));
  builder.experimental().SetInterceptorCreators(std::move(interceptors));
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (!server) {
    std::fprintf(stderr, "terralux-server: error: cannot start the gRPC server\n");
    return 1;
  }
  const int limit = service::descriptorLimit();
  int cap = service::defaultDescriptorCap(limit);
  if (o.has("max-connections"))
    cap = static_cast<int>(std::min<std::int64_t>(cap, service::openDescriptors() +
                                                           o.integer("max-connections")));
  listener.setCap(cap);
  listener.start(std::move(acceptor));
  std::fprintf(stderr, "terralux-server: listening on %s:%d, %d workers, cache %zu MiB, "
               "descriptors up to %d of %d\n",
               listener.host().c_str(), listener.port(), pool.workers(), cacheMb, cap, limit);

  // From now on SIGTERM / SIGINT stop accepting calls, let streams in flight finish for up
  // to 8 s (then they end with UNAVAILABLE; clients retry elsewhere), cut unary calls off at
  // 10 s, and exit.
  signals.serving([&](int sig) {
    std::fprintf(stderr, "terralux-server: signal %d, shutting down\n", sig);
    // Streams get 8 s and unary calls 10; a worker stuck past that (a read that never
    // returns) must not keep the process: at 15 s it ends, saying so.
    std::thread([] {
      std::this_thread::sleep_for(std::chrono::seconds(15));
      std::fprintf(stderr, "terralux-server: shutdown did not finish within 15 s (a worker is "
                   "stuck); exiting without it\n");
      std::fflush(stderr);
      std::_Exit(1);
    }).detach();
    listener.stop();
    tiles.beginShutdown(std::chrono::seconds(8));
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(10));
  });
  server->Wait();
  signals.join();
  pool.shutdown();
  std::fprintf(stderr, "terralux-server: stopped; %ld tiles computed, %ld of them for callers "
               "that had gone, %ld jobs dropped unrun\n",
               tiles.computedTiles(), tiles.abandonedTiles(), tiles.droppedJobs());
  const service::SharedHorizons::Counts h = cache.horizonCounts();
  std::fprintf(stderr, "terralux-server: horizons: %ld computed, %ld read from the disk cache "
               "(%ld after waiting for another replica), %ld leases taken over, %ld computed "
               "unshared\n", h.computed, h.loaded, h.waited, h.taken_over, h.unshared);
  if (const int pending = loads.counts().pending; pending > 0) {
    // A load that never returned (a hung store) still runs on its thread, over the registry:
    // end here rather than unwind under it.
    std::fprintf(stderr, "terralux-server: %d terrain loads had not ended; exiting without "
                 "waiting for them\n", pending);
    std::fflush(stderr);
    std::_Exit(0);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o(specs(), argc, argv, 1);
    if (o.has("help")) {
      std::printf("usage: terralux-server [options]\n%s", Options::help(specs()).c_str());
      return 0;
    }
    // Block the signals before any thread starts, so that sigwait receives them.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGTERM);
    sigaddset(&signals, SIGINT);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    // A write to a closed socket (a Redis that went away, --redis) is an error to handle,
    // not the end of the process.
    std::signal(SIGPIPE, SIG_IGN);
    // Nor is a write past a file-size limit (RLIMIT_FSIZE): the cache's store fails, saying so.
    std::signal(SIGXFSZ, SIG_IGN);
    service::quietProtobufLog();
    return run(o);
  } catch (const UsageError& e) {
    return options::fail("terralux-server", e.what(), 1);
  } catch (const std::exception& e) {
    return options::fail("terralux-server", e.what(), 1);
  }
}
