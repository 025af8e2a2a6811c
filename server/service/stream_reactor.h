// What both of the service's streams (StreamLightmaps, WatchTerrain) share: one write at a
// time, the status they end with set once, Finish as the last thing a reaction does.
#pragma once

#include <chrono>
#include <mutex>

#include <grpcpp/grpcpp.h>

#include "service/request_log.h"

namespace terralux::service {

// After Finish the reactor may be gone.
template <class T>
class StreamReactor : public grpc::ServerWriteReactor<T> {
 public:
  explicit StreamReactor(const grpc::CallbackServerContext& context)
      : deadline_(context.deadline()) {}

  void OnWriteDone(bool ok) override {
    std::unique_lock lock(mutex_);
    writing_ = false;
    if (ok)
      ++written_;
    else
      end({grpc::StatusCode::CANCELLED, "the client went away"});
    step(lock);
  }
  void OnCancel() override {
    std::unique_lock lock(mutex_);
    // Logged as what happened: the client's deadline (within 100 ms: its cancel at its own
    // deadline can arrive before the server's copy of it passes), or the client itself.
    if (deadline_ <= std::chrono::system_clock::now() + std::chrono::milliseconds(100))
      end({grpc::StatusCode::DEADLINE_EXCEEDED, "the client's deadline passed"});
    else
      end({grpc::StatusCode::CANCELLED, "cancelled by the client"});
    step(lock);
  }

 protected:
  // Does what the stream's state calls for: write, or finish. Called under `lock`, as the
  // last thing a reaction does.
  virtual void step(std::unique_lock<std::mutex>& lock) = 0;
  void end(const grpc::Status& s) {
    if (ending_) return;
    ending_ = true;
    status_ = s;
  }
  void write(T message) {
    current_ = std::move(message);
    writing_ = true;
    this->StartWrite(&current_);
  }
  // Logs `record` with the status the stream ends with, then ends it.
  void finish(std::unique_lock<std::mutex>& lock, RequestLog& log, RequestRecord record) {
    finished_ = true;
    record.status = status_;
    record.tiles = written_;
    log.write(record);
    lock.unlock();
    this->Finish(record.status);
  }

  const std::chrono::system_clock::time_point deadline_;  // the client's
  std::mutex mutex_;
  T current_;  // guarded by mutex_: the write in flight
  bool writing_ = false, ending_ = false, finished_ = false;  // guarded by mutex_
  int written_ = 0;                                           // guarded by mutex_
  grpc::Status status_;  // guarded by mutex_: what the stream ends with
};

}  // namespace terralux::service
