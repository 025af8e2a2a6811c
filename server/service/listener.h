// The server's listening sockets, owned here and their connections handed to gRPC
// (grpc::experimental::ExternalConnectionAcceptor). gRPC's own listener (1.51) stops
// accepting for good once one accept4 fails with EMFILE; this one keeps the process's
// descriptors below a cap, closes connections past it at once (the client sees a reset and
// retries), and accepts again as soon as descriptors are free.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/server_builder.h>

namespace terralux::service {

// The descriptor limit of this process (RLIMIT_NOFILE, soft), and the cap on descriptors
// below it that leaves room for files, caches and Redis: the limit less an eighth of it, at
// least 32 and at most 256 kept back.
int descriptorLimit();
int defaultDescriptorCap(int limit);
// Descriptors this process has open now (/proc/self/fd).
int openDescriptors();

class Listener {
 public:
  // Binds HOST:PORT (an IPv4 or [IPv6] address or a host name; port 0 picks one), so that a
  // port in use is said at once; listening starts with start(). Throws std::runtime_error
  // naming the address.
  explicit Listener(const std::string& address);
  ~Listener();
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;

  // A connection whose descriptor would be numbered at or above `cap` is closed at once
  // (descriptors are numbered lowest free first, so then that many are open). Before start().
  void setCap(int cap) { cap_ = cap; }
  // Accepts on a thread of its own from now on, handing each connection to `acceptor`.
  void start(std::unique_ptr<grpc::experimental::ExternalConnectionAcceptor> acceptor);
  // Stops accepting (before the gRPC server shuts down); idempotent.
  void stop();

  int port() const { return port_; }
  const std::string& host() const { return host_; }
  long accepted() const { return accepted_.load(); }
  long refused() const { return refused_.load(); }  // closed at once: over the cap or EMFILE

 private:
  void loop();
  void acceptOne(int listenFd);
  std::string host_;
  int port_ = 0;
  int cap_ = 0;
  std::vector<int> fds_;  // listening sockets
  int wake_ = -1;         // eventfd: stop() wakes the loop
  int spare_ = -1;        // a descriptor held back, closed to accept-and-close under EMFILE
  std::chrono::steady_clock::time_point restUntil_{};  // EMFILE with no spare: no accept before
  std::unique_ptr<grpc::experimental::ExternalConnectionAcceptor> acceptor_;
  std::atomic<long> accepted_{0}, refused_{0};
  std::thread thread_;
};

}  // namespace terralux::service
