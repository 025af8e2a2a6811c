// Memory a server holds for streams that are never read: C client addresses (127.0.0.2,
// 127.0.0.3, ...) each open S StreamHorizonTiles calls (every tile of level 0, with heights)
// and read one tile of each, then nothing; the server's resident memory is read from
// /proc/PID/status while they are held and 3 s after they are cancelled.
//   held_streams PORT SERVER_PID [CLIENTS [STREAMS [TERRAIN]]]
// Prints one JSON object: streams admitted and refused, the server's VmRSS before, while
// held and after, and its VmHWM (peak).
#include <arpa/inet.h>
#include <grpcpp/create_channel_posix.h>
#include <grpcpp/grpcpp.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "terralux/v1/terralux.grpc.pb.h"

namespace {

namespace v1 = terralux::v1;

// kB of `field` ("VmRSS", "VmHWM") in /proc/PID/status.
long procStatus(int pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
  return -1;
}

// A channel whose one connection comes from `source`.
std::shared_ptr<grpc::Channel> channelFrom(const std::string& source, int port) {
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in from{}, to{};
  from.sin_family = to.sin_family = AF_INET;
  inet_pton(AF_INET, source.c_str(), &from.sin_addr);
  inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  if (bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from) != 0 ||
      connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to) != 0) {
    std::perror(source.c_str());
    std::exit(1);
  }
  return grpc::CreateInsecureChannelFromFd("127.0.0.1:" + std::to_string(port), fd);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: held_streams PORT SERVER_PID [CLIENTS [STREAMS [TERRAIN]]]\n");
    return 2;
  }
  const int port = std::stoi(argv[1]), pid = std::stoi(argv[2]);
  const int clients = argc > 3 ? std::stoi(argv[3]) : 8, streams = argc > 4 ? std::stoi(argv[4]) : 16;
  const std::string terrain = argc > 5 ? argv[5] : "demo";
  auto info = v1::Terralux::NewStub(channelFrom("127.0.0.1", port));
  v1::GetTerrainRequest tr;
  tr.set_terrain(terrain);
  v1::TerrainInfo t;
  grpc::ClientContext tc;
  if (const grpc::Status s = info->GetTerrain(&tc, tr, &t); !s.ok()) {
    std::fprintf(stderr, "GetTerrain: %s\n", s.error_message().c_str());
    return 1;
  }
  v1::StreamHorizonTilesRequest request;
  request.set_terrain(terrain);
  request.set_with_elevation(true);
  for (int y = 0; y < t.tiles_y(); ++y)
    for (int x = 0; x < t.tiles_x(); ++x) {
      v1::TileId* id = request.add_tiles();
      id->set_x(x);
      id->set_y(y);
    }
  const long before = procStatus(pid, "VmRSS");
  struct Held {
    std::unique_ptr<v1::Terralux::Stub> stub;
    std::unique_ptr<grpc::ClientContext> context;
    std::unique_ptr<grpc::ClientReader<v1::HorizonTile>> reader;
  };
  std::vector<Held> held;
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  int refused = 0;
  for (int c = 0; c < clients; ++c) {
    channels.push_back(channelFrom("127.0.0." + std::to_string(c + 2), port));
    for (int i = 0; i < streams; ++i) {
      Held h{v1::Terralux::NewStub(channels.back()), std::make_unique<grpc::ClientContext>(), {}};
      h.reader = h.stub->StreamHorizonTiles(h.context.get(), request);
      v1::HorizonTile first;
      if (h.reader->Read(&first)) {
        held.push_back(std::move(h));
      } else {
        h.reader->Finish();
        ++refused;
      }
    }
  }
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the windows fill
  const long during = procStatus(pid, "VmRSS");
  for (Held& h : held) h.context->TryCancel();
  for (Held& h : held) h.reader->Finish();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const long after = procStatus(pid, "VmRSS"), peak = procStatus(pid, "VmHWM");
  std::printf("{\"clients\": %d, \"streams_each\": %d, \"admitted\": %zu, \"refused\": %d, "
              "\"rss_mib_before\": %.0f, \"rss_mib_held\": %.0f, \"rss_mib_after_cancel\": %.0f, "
              "\"peak_mib\": %.0f}\n",
              clients, streams, held.size(), refused, before / 1024.0, during / 1024.0,
              after / 1024.0, peak / 1024.0);
  return 0;
}
