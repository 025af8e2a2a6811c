#include "service/embedded_server.h"

#include <chrono>
#include <stdexcept>
#include <thread>

#include "service/unparseable_requests.h"

namespace terralux::service {

EmbeddedServer::EmbeddedServer(EmbeddedServerSettings settings)
    : settings_(std::move(settings)), registry_(std::make_shared<TerrainRegistry>()) {
  TerrainLoads::check(settings_.terrains);  // malformed or twice: before any load
  for (const std::string& spec : settings_.terrains) {
    const auto [name, path] = TerrainLoads::split(spec);
    registry_->add(loadTerrain(name, path, settings_.load));
  }
  if (settings_.terrains.empty())
    registry_->add(makeDemoTerrain("demo", settings_.demo, settings_.load.terrain));
  if (!settings_.cache_dir.empty())
    disk_ = std::make_unique<DiskCache>(settings_.cache_dir, settings_.cache_dir_mb << 20);
  const int workers = settings_.workers > 0
                          ? settings_.workers
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  compute_ = std::make_unique<ThreadPool>(workers);
  cache_ = std::make_unique<GeometryCache>(settings_.cache_mb << 20, *compute_, disk_.get(),
                                           settings_.horizon_method);
  pool_ = std::make_unique<WorkerPool>(workers, 1024);
  service_ = std::make_unique<TileService>(*registry_, *cache_, *pool_, settings_.limits,
                                           settings_.log);
  grpc::ServerBuilder builder;
  if (!settings_.listen.empty())
    builder.AddListeningPort(settings_.listen,
                             settings_.credentials ? settings_.credentials
                                                   : grpc::InsecureServerCredentials(),
                             &port_);
  builder.RegisterService(service_.get());
  builder.SetMaxSendMessageSize(64 << 20);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> creators;
  creators.push_back(unparseableRequests(service_->requestLog()));
  builder.experimental().SetInterceptorCreators(std::move(creators));
  server_ = builder.BuildAndStart();
  if (!server_ || (!settings_.listen.empty() && port_ == 0)) {
    pool_->shutdown();
    throw std::runtime_error("terralux: cannot listen on " + settings_.listen);
  }
}

EmbeddedServer::~EmbeddedServer() {
  service_->beginShutdown(std::chrono::milliseconds(0));
  server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  pool_->shutdown();
}

std::string EmbeddedServer::target() const {
  if (settings_.listen.empty()) return {};
  const auto colon = settings_.listen.rfind(':');
  return settings_.listen.substr(0, colon) + ":" + std::to_string(port_);
}

std::shared_ptr<grpc::Channel> EmbeddedServer::channel() {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  return server_->InProcessChannel(args);
}

}  // namespace terralux::service
