// Readers of the service's streams for the flood and resource tests: the callback API, no
// thread per call.
#pragma once

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>
#include <tuple>

#include "terralux/v1/terralux.grpc.pb.h"

namespace terralux::service {

// Waits (bounded) for `count` events.
struct Countdown {
  void add() {
    std::lock_guard lock(mutex);
    ++done;
    changed.notify_all();
  }
  bool waitFor(int count, std::chrono::seconds limit) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, limit, [&] { return done >= count; });
  }
  std::mutex mutex;
  std::condition_variable changed;
  int done = 0;
};

// One stream read by the callback API (no thread per call): it records each tile, and may
// cancel after `cancelAfter` tiles or stop reading after `stopAfter`.
struct Reader final : grpc::ClientReadReactor<v1::LightmapTile> {
  Reader(v1::Terralux::Stub& stub, const v1::StreamLightmapsRequest& request, Countdown& started,
         Countdown& finished, int cancelAfter, int stopAfter)
      : started_(started), finished_(finished), cancelAfter_(cancelAfter), stopAfter_(stopAfter) {
    stub.async()->StreamLightmaps(&context, &request, this);
    StartRead(&tile_);
    StartCall();
  }
  void OnReadDone(bool ok) override {
    if (!ok) return;
    const int n = ++got;
    if (!seen.insert({tile_.tile().x(), tile_.tile().y(), tile_.step()}).second) ++twice;
    if (n == 1) started_.add();
    if (n == cancelAfter_) context.TryCancel();
    if (n == stopAfter_) return;  // reads no more: the server's writes to it back up
    StartRead(&tile_);
  }
  void OnDone(const grpc::Status& s) override {
    status = s;
    finished_.add();
  }

  grpc::ClientContext context;
  std::atomic<int> got{0};
  int twice = 0;
  std::set<std::tuple<int, int, int>> seen;
  grpc::Status status;

 private:
  v1::LightmapTile tile_;
  Countdown &started_, &finished_;
  int cancelAfter_, stopAfter_;
};

}  // namespace terralux::service
