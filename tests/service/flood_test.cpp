// Floods against a 2-worker server: many streams and thousands of unary calls from one
// client. The server's threads do not grow with the calls, every stream that is read to its
// end gets every tile once, another client is served meanwhile, and nothing is computed for
// a caller that has gone.
#include <gtest/gtest.h>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>
#include <tuple>

#include "client.h"
#include "stream_readers.h"
#include "worker_gate.h"
#include "test_server.h"

namespace terralux::service {
namespace {

using Clock = std::chrono::steady_clock;

// The threads of this process (server and clients both), from /proc/self/status.
int threads() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
  return -1;
}

// A quiet server with two clients: the flood comes from 127.0.0.1, the other client from
// [::1].
std::unique_ptr<TestServer> floodServer(ServiceLimits limits, std::size_t queue,
                                        std::unique_ptr<ServedTerrain> terrain = testTerrain(128, 32, 8)) {
  return std::make_unique<TestServer>(2, limits, nullptr, std::move(terrain),
                                      [](const std::string&) {}, queue, true);
}

std::unique_ptr<v1::Terralux::Stub> stub(const std::string& target, int channel = 0) {
  return client::stubOnOwnChannel(target, channel);
}

// Cheap tiles: sun only, no interreflection.
v1::LightingParameters cheapLighting() {
  v1::LightingParameters l = lighting();
  l.set_interreflection(v1::INTERREFLECTION_NONE);
  l.set_disable_sky(true);
  return l;
}

v1::GetLightmapRequest oneTile() {
  v1::GetLightmapRequest r;
  r.set_terrain("demo");
  *r.mutable_lighting() = cheapLighting();
  return r;
}

TEST(Flood, TwoHundredStreamsOnTwoWorkersKeepTheirThreadsBoundedAndAnotherClientServed) {
  constexpr int kStreams = 200, kCancelled = 25, kStopped = 10, kChannels = 4;
  ServiceLimits limits;
  limits.max_streams_per_client = kStreams;
  const auto server = floodServer(limits, 64);
  TestServer& s = *server;
  std::vector<std::unique_ptr<v1::Terralux::Stub>> stubs;
  for (int i = 0; i < kChannels; ++i) stubs.push_back(stub(s.target(), i));
  // Every stream: 4 x 2 tiles, fully lit (a ms or so a tile, so that work queues).
  v1::StreamLightmapsRequest request;
  request.set_terrain("demo");
  request.set_x1(3);
  request.set_y1(1);
  *request.mutable_lighting() = lighting();
  constexpr int kTiles = 8;

  const int before = threads();
  Countdown started, finished, stoppedFinished;
  std::vector<std::unique_ptr<Reader>> readers;
  auto cancels = [&](int i) { return i % 8 == 1 && i / 8 < kCancelled; };  // spread out
  auto stops = [&](int i) { return i % 8 == 5 && i / 8 < kStopped; };
  for (int i = 0; i < kStreams; ++i)
    readers.push_back(std::make_unique<Reader>(*stubs[i % kChannels], request, started,
                                               stops(i) ? stoppedFinished : finished,
                                               cancels(i) ? 2 : -1, stops(i) ? 1 : -1));
  // The test's own sampler (one thread), every 10 ms while the flood lasts.
  std::atomic<int> peak{threads()};
  std::jthread sampler([&](std::stop_token stop) {
    while (!stop.stop_requested()) {
      peak = std::max(peak.load(), threads());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  ASSERT_TRUE(started.waitFor(kStreams, std::chrono::seconds(20)));

  // Another client, during the flood (the stopped readers hold their streams open).
  auto other = stub(s.otherTarget());
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(5));
  v1::LightmapTile tile;
  const auto t0 = Clock::now();
  const grpc::Status answer = other->GetLightmap(&ctx, oneTile(), &tile);
  const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_TRUE(answer.ok()) << answer.error_message();
  EXPECT_LT(waited, 5.0);

  ASSERT_TRUE(finished.waitFor(kStreams - kStopped, std::chrono::seconds(60)))
      << finished.done << " of " << kStreams - kStopped << " streams finished";
  int complete = 0, cancelled = 0;
  for (int i = 0; i < kStreams; ++i) {
    Reader& r = *readers[i];
    if (stops(i)) continue;
    if (cancels(i)) {
      cancelled += r.status.error_code() == grpc::StatusCode::CANCELLED;
      continue;
    }
    EXPECT_TRUE(r.status.ok()) << i << ": " << r.status.error_message();
    EXPECT_EQ(r.twice, 0) << i;
    complete += r.got == kTiles && r.seen.size() == static_cast<std::size_t>(kTiles);
  }
  EXPECT_EQ(complete, kStreams - kCancelled - kStopped);
  EXPECT_EQ(cancelled, kCancelled);
  for (int i = 0; i < kStreams; ++i)
    if (stops(i)) readers[i]->context.TryCancel();
  EXPECT_TRUE(stoppedFinished.waitFor(kStopped, std::chrono::seconds(10)));
  sampler.request_stop();
  sampler.join();
  // Fixed, whatever the number of streams: the pools, gRPC's own threads, the test's.
  std::printf("  threads: %d before the flood, peak %d during it\n", before, peak.load());
  EXPECT_LT(peak, 64);
  EXPECT_GT(s.service.droppedJobs(), 0);  // the cancelled streams' queued tiles
}

// Unary calls of one client, issued at once by the callback API; each records its status.
struct UnaryFlood {
  struct Call {
    grpc::ClientContext context;
    v1::LightmapTile reply;
    grpc::Status status;
  };
  UnaryFlood(v1::Terralux::Stub& stub, const v1::GetLightmapRequest& request, int n)
      : calls(n) {
    for (Call& c : calls) {
      c.context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
      stub.async()->GetLightmap(&c.context, &request, &c.reply, [&c, this](grpc::Status st) {
        c.status = std::move(st);
        finished.add();
      });
    }
  }
  void cancel() {
    for (Call& c : calls) c.context.TryCancel();
  }
  int count(grpc::StatusCode code) const {
    return static_cast<int>(std::count_if(calls.begin(), calls.end(), [&](const Call& c) {
      return c.status.error_code() == code;
    }));
  }
  std::vector<Call> calls;
  Countdown finished;
};

TEST(Flood, ThreeThousandUnaryCallsFromOneClientLeaveAnotherServedWithinASecond) {
  constexpr int kCalls = 3000;
  ServiceLimits limits;
  limits.max_unary_per_client = 32;
  const auto server = floodServer(limits, 256, testTerrain());  // tiles of 64, fully lit
  TestServer& s = *server;
  auto flooder = stub(s.target());
  v1::GetLightmapRequest request = oneTile();
  *request.mutable_lighting() = lighting();
  UnaryFlood flood(*flooder, request, kCalls);
  // The other client, while they are pending.
  auto other = stub(s.otherTarget());
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(1));
  v1::LightmapTile tile;
  const grpc::Status answer = other->GetLightmap(&ctx, request, &tile);
  EXPECT_TRUE(answer.ok()) << answer.error_message();
  flood.cancel();
  ASSERT_TRUE(flood.finished.waitFor(kCalls, std::chrono::seconds(20)));
  const int ok = flood.count(grpc::StatusCode::OK);
  const int refused = flood.count(grpc::StatusCode::RESOURCE_EXHAUSTED);
  const int cancelled = flood.count(grpc::StatusCode::CANCELLED);
  std::printf("  %d ok, %d refused, %d cancelled; %ld computed, %ld dropped\n", ok, refused,
              cancelled, s.service.computedTiles(), s.service.droppedJobs());
  EXPECT_EQ(ok + refused + cancelled, kCalls);
  EXPECT_GT(refused, 0);  // over the client's limit, at once
}

// Calls cancelled while every worker is busy end at once and are never computed.
TEST(Flood, CancelledCallsAreDroppedBeforeTheyStart) {
  constexpr int kCalls = 100;
  ServiceLimits limits;
  limits.max_unary_per_client = 32;
  const auto server = floodServer(limits, 256);
  TestServer& s = *server;
  // Both workers held by jobs of the test's own until it lets them go.
  WorkerGate gate(s.pool);
  ASSERT_TRUE(gate.held());
  auto flooder = stub(s.target());
  UnaryFlood flood(*flooder, oneTile(), kCalls);
  // The ones over the client's limit are refused at once; the admitted ones wait, then their
  // callers go.
  ASSERT_TRUE(flood.finished.waitFor(kCalls - 32, std::chrono::seconds(10)));
  ASSERT_EQ(s.pool.queued(), 32u);
  flood.cancel();
  ASSERT_TRUE(flood.finished.waitFor(kCalls, std::chrono::seconds(10)));
  // The server takes them out of the queue when it hears of the cancel, workers still busy.
  for (int i = 0; i < 400 && s.service.droppedJobs() < 32; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  gate.open();
  for (int i = 0; i < 400 && (s.pool.busy() > 0 || s.pool.queued() > 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(flood.count(grpc::StatusCode::CANCELLED), 32);
  EXPECT_EQ(flood.count(grpc::StatusCode::RESOURCE_EXHAUSTED), kCalls - 32);
  EXPECT_EQ(s.service.droppedJobs(), 32);
  EXPECT_EQ(s.service.computedTiles(), 0);
  EXPECT_EQ(s.service.abandonedTiles(), 0);
}

// The work queue's own bound (every client's calls together), below the per-client limits:
// with the workers held and 8 places, 8 calls of a client wait and the other 12 are refused at
// once, RESOURCE_EXHAUSTED saying the queue is full.
TEST(Flood, AFullWorkQueueRefusesWithResourceExhausted) {
  ServiceLimits limits;
  limits.max_unary_per_client = 64;
  const auto server = floodServer(limits, 8);
  TestServer& s = *server;
  WorkerGate gate(s.pool);
  ASSERT_TRUE(gate.held());
  auto flooder = stub(s.target());
  UnaryFlood flood(*flooder, oneTile(), 20);
  ASSERT_TRUE(flood.finished.waitFor(12, std::chrono::seconds(10)));
  EXPECT_EQ(s.pool.queued(), 8u);
  EXPECT_EQ(flood.count(grpc::StatusCode::RESOURCE_EXHAUSTED), 12);
  int full = 0;
  for (const auto& c : flood.calls)
    full += c.status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED &&
            c.status.error_message().find("work queue is full") != std::string::npos;
  EXPECT_EQ(full, 12);
  gate.open();
  ASSERT_TRUE(flood.finished.waitFor(20, std::chrono::seconds(30)));
  EXPECT_EQ(flood.count(grpc::StatusCode::OK), 8);
}

// A call whose caller goes while a worker computes it is counted as abandoned work (the
// load measurements report it): here the deadline passes during a cold level's horizons.
TEST(Flood, ATileFinishedAfterItsCallerWentCountsAsAbandoned) {
  const auto server = floodServer({}, 64, testTerrain(1024, 256, 32));
  TestServer& s = *server;
  auto client = stub(s.target());
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(50));
  v1::LightmapTile tile;
  const grpc::Status answer = client->GetLightmap(&ctx, oneTile(), &tile);
  EXPECT_EQ(answer.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  for (int i = 0; i < 3000 && s.service.computedTiles() < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(s.service.computedTiles(), 1);  // started before its deadline, so computed
  for (int i = 0; i < 100 && s.service.abandonedTiles() < 1; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(s.service.abandonedTiles(), 1);
  EXPECT_EQ(s.service.droppedJobs(), 0);
}

}  // namespace
}  // namespace terralux::service
