#include "service/listener.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace terralux::service {

int descriptorLimit() {
  rlimit r{};
  if (getrlimit(RLIMIT_NOFILE, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return 1 << 20;
  return static_cast<int>(std::min<rlim_t>(r.rlim_cur, 1 << 30));
}

int defaultDescriptorCap(int limit) {
  return limit - std::clamp(limit / 8, 32, 256);
}

int openDescriptors() {
  std::error_code ec;
  int n = 0;
  for (std::filesystem::directory_iterator it("/proc/self/fd", ec), end; !ec && it != end;
       it.increment(ec))
    ++n;
  return n;
}

namespace {

[[noreturn]] void fail(const std::string& address, const std::string& what) {
  throw std::runtime_error("cannot listen on " + address + ": " + what);
}

// HOST:PORT into its parts; [v6] loses its brackets, an empty host or * is any address.
std::pair<std::string, std::string> split(const std::string& address) {
  const auto colon = address.rfind(':');
  if (colon == std::string::npos || colon + 1 == address.size())
    fail(address, "expected HOST:PORT");
  std::string host = address.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  if (host == "*") host.clear();
  return {host, address.substr(colon + 1)};
}

int boundPort(int fd) {
  sockaddr_storage a{};
  socklen_t len = sizeof a;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) return 0;
  return a.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&a)->sin6_port)
                                 : ntohs(reinterpret_cast<sockaddr_in*>(&a)->sin_port);
}

}  // namespace

Listener::Listener(const std::string& address) : cap_(defaultDescriptorCap(descriptorLimit())) {
  const auto [host, port] = split(address);
  host_ = host.empty() ? "[::]" : host.find(':') != std::string::npos ? "[" + host + "]" : host;
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
  addrinfo* found = nullptr;
  if (const int e = getaddrinfo(host.empty() ? nullptr : host.c_str(), port.c_str(), &hints, &found))
    fail(address, gai_strerror(e));
  std::unique_ptr<addrinfo, decltype(&freeaddrinfo)> list(found, freeaddrinfo);
  int count = 0;
  for (const addrinfo* a = found; a; a = a->ai_next) ++count;
  for (const addrinfo* a = found; a; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) continue;
    const int one = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    // Several addresses (localhost: 127.0.0.1 and ::1) bind one each; one IPv6 "any" alone
    // takes IPv4 too.
    if (a->ai_family == AF_INET6) {
      const int only = count > 1 ? 1 : 0;
      setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &only, sizeof only);
    }
    sockaddr_storage where{};
    std::memcpy(&where, a->ai_addr, a->ai_addrlen);
    if (port_ != 0) {  // port 0 with several addresses: the first one's port for all
      if (where.ss_family == AF_INET6)
        reinterpret_cast<sockaddr_in6*>(&where)->sin6_port = htons(static_cast<std::uint16_t>(port_));
      else
        reinterpret_cast<sockaddr_in*>(&where)->sin_port = htons(static_cast<std::uint16_t>(port_));
    }
    // Bound now (a port in use is said at once), listening from start(): until then a
    // connection is refused, not left waiting in a backlog nobody accepts from.
    if (bind(fd, reinterpret_cast<sockaddr*>(&where), a->ai_addrlen) != 0) {
      const int e = errno;
      close(fd);
      if (count == 1 || e == EADDRINUSE) {
        for (int f : fds_) close(f);
        fail(address, std::strerror(e));
      }
      continue;  // an address family this machine lacks (no IPv6, say)
    }
    port_ = boundPort(fd);
    fds_.push_back(fd);
  }
  if (fds_.empty()) fail(address, "no address to bind");
  wake_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake_ < 0) {
    for (int f : fds_) close(f);
    fail(address, std::string("eventfd: ") + std::strerror(errno));
  }
  spare_ = open("/dev/null", O_RDONLY | O_CLOEXEC);
}

Listener::~Listener() {
  stop();
  for (int fd : fds_) close(fd);
  if (wake_ >= 0) close(wake_);
  if (spare_ >= 0) close(spare_);
}

void Listener::start(std::unique_ptr<grpc::experimental::ExternalConnectionAcceptor> acceptor) {
  for (int fd : fds_)
    if (listen(fd, 1024) != 0)
      throw std::runtime_error(std::string("cannot listen on ") + host_ + ":" +
                               std::to_string(port_) + ": " + std::strerror(errno));
  acceptor_ = std::move(acceptor);
  thread_ = std::thread([this] { loop(); });
}

void Listener::stop() {
  if (!thread_.joinable()) return;
  const std::uint64_t one = 1;
  if (write(wake_, &one, sizeof one) < 0) {
    // The eventfd cannot be full; nothing else to do but wait for the poll's timeout.
  }
  thread_.join();
}

void Listener::loop() {
  std::vector<pollfd> polled;
  for (int fd : fds_) polled.push_back({fd, POLLIN, 0});
  polled.push_back({wake_, POLLIN, 0});
  for (;;) {
    // Out of descriptors with no spare left: the listening sockets rest 100 ms (their backlog
    // would keep poll ready and spin), only the wake-up is watched.
    const bool resting = std::chrono::steady_clock::now() < restUntil_;
    for (std::size_t i = 0; i + 1 < polled.size(); ++i) polled[i].events = resting ? 0 : POLLIN;
    if (poll(polled.data(), polled.size(), 100) < 0 && errno != EINTR) {
      std::fprintf(stderr, "terralux-server: error: the listener stops: poll: %s\n",
                   std::strerror(errno));
      return;
    }
    if (polled.back().revents & POLLIN) return;
    for (std::size_t i = 0; i + 1 < polled.size(); ++i)
      if (polled[i].revents & POLLIN) acceptOne(polled[i].fd);
  }
}

void Listener::acceptOne(int listenFd) {
  // The spare descriptor, given up under EMFILE, taken back as soon as one is free.
  if (spare_ < 0) spare_ = open("/dev/null", O_RDONLY | O_CLOEXEC);
  // Until the backlog is empty; a connection refused is closed before the next.
  for (int burst = 0; burst < 256; ++burst) {
    // Non-blocking, as gRPC's own listener hands them over, with Nagle off.
    const int fd = accept4(listenFd, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
    const int acceptErrno = errno;
    bool refuse = false;
    if (fd < 0) {
      if (acceptErrno == EAGAIN || acceptErrno == EWOULDBLOCK || acceptErrno == EINTR) return;
      if (acceptErrno != EMFILE && acceptErrno != ENFILE) return;  // ECONNABORTED and such: next
      // Out of descriptors (files took the room): the spare makes room to accept and close
      // one, so that the client is told now rather than left in the backlog.
      if (spare_ < 0) {  // rest the listening sockets; poll's timeout tries again
        restUntil_ = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
        return;
      }
      close(spare_);
      const int late = accept4(listenFd, nullptr, nullptr, SOCK_CLOEXEC);
      if (late >= 0) close(late);
      spare_ = open("/dev/null", O_RDONLY | O_CLOEXEC);
      refuse = true;
    } else if (fd >= cap_) {
      close(fd);
      refuse = true;
    }
    if (refuse) {
      const long n = ++refused_;
      // One line per doubling: the first refusal, the second, the fourth, ...
      if (n == 1 || (n & (n - 1)) == 0)
        std::fprintf(stderr, "terralux-server: refused %ld connections so far: %s (the cap is "
                     "%d descriptors of the limit of %d; silent connections close after a few "
                     "seconds)\n", n,
                     fd < 0 ? std::strerror(acceptErrno) : "too many open descriptors", cap_,
                     descriptorLimit());
      continue;
    }
    ++accepted_;
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    grpc::experimental::ExternalConnectionAcceptor::NewConnectionParameters p;
    p.listener_fd = listenFd;
    p.fd = fd;
    acceptor_->HandleNewConnection(&p);  // gRPC owns fd from here
  }
}

}  // namespace terralux::service
