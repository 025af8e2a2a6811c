// What no client can take from the others: calls whose cost is known from the request are
// refused before any work; the memory of calls in progress has one budget for all clients;
// callers sharing an address take turns by connection; a job that throws leaves its worker.
#include <gtest/gtest.h>
#include <grpcpp/create_channel_posix.h>
#include <grpcpp/grpcpp.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <fcntl.h>
#include <unistd.h>

#include <future>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "client.h"
#include "service/listener.h"
#include "stream_readers.h"
#include "test_server.h"
#include "worker_gate.h"

namespace terralux::service {
namespace {

using Clock = std::chrono::steady_clock;

// A channel whose one connection comes from `source` (a loopback address other than
// 127.0.0.1): to the server, another client.
std::shared_ptr<grpc::Channel> channelFrom(const char* source, int port) {
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in from{}, to{};
  from.sin_family = to.sin_family = AF_INET;
  inet_pton(AF_INET, source, &from.sin_addr);
  inet_pton(AF_INET, "127.0.0.1", &to.sin_addr);
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&from), sizeof from), 0) << source;
  EXPECT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&to), sizeof to), 0) << source;
  return grpc::CreateInsecureChannelFromFd("127.0.0.1:" + std::to_string(port), fd);
}

grpc::Status skyTable(TestServer& s, int entries, int steps) {
  auto stub = client::stubOnOwnChannel(s.target(), 0);
  v1::GetSkyTableRequest r;
  r.set_terrain("demo");
  r.mutable_lighting()->mutable_sun()->set_azimuth_deg(135);
  r.mutable_lighting()->mutable_sun()->set_elevation_deg(30);
  r.set_entries(entries);
  r.set_steps(steps);
  r.set_azimuth_end_deg(300);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  v1::SkyTable t;
  return stub->GetSkyTable(&ctx, r, &t);
}

// Refused while every worker is held: decided from the request alone, before the call
// waits for a worker or computes anything (else it would still wait, past its deadline).
TEST(CallBounds, SkyTablesPastTheirLimitsAreRefusedBeforeAnyWork) {
  {
    // 1001 states of 16 sectors of 1024 entries: a 393 MB reply.
    TestServer s;
    WorkerGate gate(s.pool);
    ASSERT_TRUE(gate.held());
    const grpc::Status big = skyTable(s, 1024, 1000);
    EXPECT_EQ(big.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << big.error_message();
    EXPECT_NE(big.error_message().find("message limit"), std::string::npos) << big.error_message();
    // The default limit of a call's time steps is 1000 (tile_service.h, docs/service.md).
    const grpc::Status steps = skyTable(s, 2, 1001);
    EXPECT_EQ(steps.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << steps.error_message();
    EXPECT_NE(steps.error_message().find("over the limit of 1000"), std::string::npos)
        << steps.error_message();
    gate.open();
    EXPECT_TRUE(skyTable(s, 65, 2).ok());  // and the server still answers
  }
  {
    // 1024 directions: 65 states are 66,560 sector tables, over the work a call may take
    // however few entries it asks for; 1001 states of 1024 entries are 25 GB.
    TestServer s(2, {}, nullptr, testTerrain(64, 32, 1024));
    WorkerGate gate(s.pool);
    ASSERT_TRUE(gate.held());
    for (const auto& [entries, steps] : {std::pair{2, 64}, std::pair{1024, 1000}}) {
      const grpc::Status st = skyTable(s, entries, steps);
      EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
          << entries << " entries, " << steps << " steps: " << st.error_message();
      EXPECT_NE(st.error_message().find("sector tables"), std::string::npos) << st.error_message();
    }
    gate.open();
    EXPECT_TRUE(skyTable(s, 2, 1).ok());
  }
}

// Never-read streams from three client addresses, each well under its own limit of open
// streams, share one memory budget: past it they are refused, saying so; once cancelled,
// the memory is free again and another client's stream is served whole.
TEST(MemoryBudget, StreamsOfEveryClientShareOneBudget) {
  ServiceLimits limits;
  limits.memory_budget_bytes = std::size_t{16} << 20;
  // Tiles of 129^2 samples and 16 directions with heights: half a megabyte a reply, 16 tiles
  // (8.5 MB) a stream, more than a connection's flow-control window lets through unread; the
  // server holds 3.2 MB of each (a window of 4 on 2 workers, and the write in flight).
  TestServer s(2, limits, nullptr, testTerrain(512, 128, 16));
  v1::StreamHorizonTilesRequest request;
  request.set_terrain("demo");
  request.set_with_elevation(true);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      v1::TileId* t = request.add_tiles();
      t->set_x(x);
      t->set_y(y);
    }
  struct Open {
    std::unique_ptr<v1::Terralux::Stub> stub;
    std::unique_ptr<grpc::ClientContext> context;
    std::unique_ptr<grpc::ClientReader<v1::HorizonTile>> reader;
  };
  std::vector<Open> admitted;
  std::vector<std::shared_ptr<grpc::Channel>> channels;
  int refused = 0;
  for (const char* source : {"127.0.0.2", "127.0.0.3", "127.0.0.4"}) {
    channels.push_back(channelFrom(source, s.port));
    for (int i = 0; i < 8; ++i) {
      Open o{v1::Terralux::NewStub(channels.back()), std::make_unique<grpc::ClientContext>(), {}};
      o.reader = o.stub->StreamHorizonTiles(o.context.get(), request);
      v1::HorizonTile first;
      if (o.reader->Read(&first)) {  // admitted: one tile read, then no more
        admitted.push_back(std::move(o));
        continue;
      }
      const grpc::Status st = o.reader->Finish();
      EXPECT_EQ(st.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << st.error_message();
      EXPECT_NE(st.error_message().find("--memory-budget-mb"), std::string::npos)
          << st.error_message();
      ++refused;
    }
  }
  std::printf("  %zu streams admitted, %d refused; %zu of %zu bytes held\n", admitted.size(),
              refused, s.service.memory().used(), limits.memory_budget_bytes);
  EXPECT_GT(admitted.size(), 0u);
  EXPECT_GT(refused, 0);  // no client was at its own limit (16): the shared budget refused
  EXPECT_GT(s.service.memory().used(), 0u);
  for (Open& o : admitted) o.context->TryCancel();
  for (Open& o : admitted) o.reader->Finish();
  for (int i = 0; i < 2000 && s.service.memory().used() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(s.service.memory().used(), 0u);
  auto other = v1::Terralux::NewStub(channelFrom("127.0.0.5", s.port));
  grpc::ClientContext ctx;
  auto reader = other->StreamHorizonTiles(&ctx, request);
  v1::HorizonTile tile;
  int got = 0;
  while (reader->Read(&tile)) ++got;
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_EQ(got, 16);
}

// 200 streams of one address on four connections fill the queue with 800 tiles; a call from
// that address on a fifth connection waits for a job of each flow, not for the backlog.
TEST(Fairness, ACallerSharingAnAddressWaitsForAJobOfEachConnectionNotTheBacklog) {
  constexpr int kStreams = 200, kFlows = 4;
  ServiceLimits limits;
  limits.max_streams_per_client = kStreams;
  TestServer s(2, limits, nullptr, testTerrain(256, 64, 16), [](const std::string&) {});
  std::vector<std::unique_ptr<v1::Terralux::Stub>> stubs;
  for (int i = 0; i < kFlows; ++i) stubs.push_back(client::stubOnOwnChannel(s.target(), i));
  v1::StreamLightmapsRequest request;
  request.set_terrain("demo");
  request.set_x1(1);
  request.set_y1(1);
  *request.mutable_lighting() = lighting();
  Countdown started, finished;
  std::vector<std::unique_ptr<Reader>> readers;
  for (int i = 0; i < kStreams; ++i)
    readers.push_back(
        std::make_unique<Reader>(*stubs[i % kFlows], request, started, finished, -1, -1));
  for (int i = 0; i < 2000 && s.pool.queued() < 600; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const std::size_t queued = s.pool.queued();
  ASSERT_GE(queued, 600u) << "the flood did not queue";
  auto caller = client::stubOnOwnChannel(s.target(), kFlows);  // the same address, 127.0.0.1
  v1::GetLightmapRequest one;
  one.set_terrain("demo");
  *one.mutable_lighting() = lighting(200, 30);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  v1::LightmapTile tile;
  const long before = s.service.computedTiles();
  const grpc::Status answer = caller->GetLightmap(&ctx, one, &tile);
  const long during = s.service.computedTiles() - before;
  std::printf("  %zu tiles queued; %ld computed before the caller's tile came back\n", queued,
              during);
  EXPECT_TRUE(answer.ok()) << answer.error_message();
  // A round: one job of each of the five flows, on either worker; two rounds at most.
  EXPECT_LE(during, 2 * (kFlows + 1) + 2);
  ASSERT_TRUE(finished.waitFor(kStreams, std::chrono::seconds(120)));
}

// The listener's cap (listener.h): the descriptor limit less an eighth of it, at least 32
// and at most 256 kept back for files, caches and Redis; and the count it is held to is the
// process's open descriptors, one more for each file opened.
TEST(DescriptorCap, IsTheLimitLessAnEighthKeepingBack32To256) {
  EXPECT_EQ(defaultDescriptorCap(256), 224);      // an eighth is 32
  EXPECT_EQ(defaultDescriptorCap(128), 96);       // an eighth is 16: 32 kept back
  EXPECT_EQ(defaultDescriptorCap(1024), 896);     // an eighth, 128
  EXPECT_EQ(defaultDescriptorCap(65536), 65280);  // an eighth is 8192: 256 kept back
  const int before = openDescriptors();
  const int fd = ::open("/dev/null", O_RDONLY);
  ASSERT_GE(fd, 0);
  EXPECT_EQ(openDescriptors(), before + 1);
  ::close(fd);
  EXPECT_EQ(openDescriptors(), before);
}

TEST(WorkerPool, FlowsOfOneClientTakeTurns) {
  WorkerPool pool(1, 0);
  WorkerGate gate(pool);
  ASSERT_TRUE(gate.held());
  std::mutex mutex;
  std::vector<std::string> order;  // guarded by mutex
  auto job = [&](std::string flow) {
    return [&, flow] {
      std::lock_guard lock(mutex);
      order.push_back(flow);
    };
  };
  for (int i = 0; i < 50; ++i)
    for (const char* flow : {"a", "b", "c"}) pool.submit(job(flow), "host", 1, flow);
  pool.submit(job("late"), "host", 1, "late");
  gate.open();
  for (int i = 0; i < 400 && pool.queued() + pool.busy() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::lock_guard lock(mutex);
  ASSERT_EQ(order.size(), 151u);
  const auto late = std::find(order.begin(), order.end(), "late") - order.begin();
  EXPECT_LE(late, 3) << "the late flow's one job ran after " << late << " others";
  EXPECT_EQ(order[0], "a");
  EXPECT_EQ(order[1], "b");
}

TEST(WorkerPool, AJobThatThrowsLeavesItsWorkerServing) {
  WorkerPool pool(1, 8);
  std::promise<void> ran;
  ASSERT_TRUE(pool.trySubmit([] { throw std::runtime_error("a job's error"); }));
  ASSERT_TRUE(pool.trySubmit([] { throw std::bad_alloc(); }));
  ASSERT_TRUE(pool.trySubmit([&] { ran.set_value(); }));
  EXPECT_EQ(ran.get_future().wait_for(std::chrono::seconds(5)), std::future_status::ready);
}

}  // namespace
}  // namespace terralux::service
