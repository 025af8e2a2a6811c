// One line of JSON per request on the server's log: what was asked, how it ended, how long it
// took. Everything a client chose (terrain names above all) is escaped and cut to a bounded
// length, so no request can forge a line, split one, or flood the log.
#pragma once

#include <grpcpp/support/status.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <string_view>

namespace terralux::service {

// `text` as the contents of a JSON string: quotes, backslashes and control bytes escaped,
// invalid UTF-8 replaced by U+FFFD, cut after `max_bytes` input bytes (on a character
// boundary) with a note of the full length.
std::string jsonEscaped(std::string_view text, std::size_t max_bytes = 256);

// A client-given name as it may appear in a status message: printable ASCII kept, anything
// else as '?', at most 64 bytes with the full length noted.
std::string shownName(std::string_view name);

struct RequestRecord {
  const char* rpc = "";
  std::string_view terrain;
  int tiles = 0;
  grpc::Status status;  // the status sent to the client
  double seconds = 0;
  std::uint64_t id = 0;      // the request's id; the client's message names it where it helps
  std::string_view detail;  // server-side detail for the operator (never sent to the client)
};

class RequestLog {
 public:
  using Sink = std::function<void(const std::string& line)>;  // one line, no newline
  explicit RequestLog(Sink sink = {});  // an empty sink writes to stderr

  std::uint64_t nextId() { return ++lastId_; }
  void write(const RequestRecord& record);

 private:
  Sink sink_;
  std::mutex mutex_;  // one line at a time
  std::atomic<std::uint64_t> lastId_{0};
};

}  // namespace terralux::service
