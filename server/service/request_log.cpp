#include "service/request_log.h"

#include <cstdio>

namespace terralux::service {

namespace {

// Length of the valid UTF-8 sequence starting at s[i], or 0 when it is not one.
std::size_t utf8Length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((b(i + k) >> 6) != 0x2) return 0;
  if (n == 2 && c < 0xC2) return 0;                           // overlong
  if (n == 3 && c == 0xE0 && b(i + 1) < 0xA0) return 0;       // overlong
  if (n == 3 && c == 0xED && b(i + 1) >= 0xA0) return 0;      // surrogates
  if (n == 4 && (c > 0xF4 || (c == 0xF0 && b(i + 1) < 0x90) || (c == 0xF4 && b(i + 1) >= 0x90)))
    return 0;
  return n;
}

}  // namespace

std::string jsonEscaped(std::string_view text, std::size_t max_bytes) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t n = utf8Length(text, i);
    if (i + std::max<std::size_t>(n, 1) > max_bytes) break;
    if (n == 0) {
      out += "\\ufffd";
      ++i;
      continue;
    }
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out.append(text.substr(i, n));
    }
    i += n;
  }
  if (i < text.size()) out += "...(" + std::to_string(text.size()) + " bytes)";
  return out;
}

std::string shownName(std::string_view name) {
  constexpr std::size_t kMax = 64;
  std::string out;
  for (std::size_t i = 0; i < name.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    out += c >= 0x20 && c < 0x7F ? static_cast<char>(c) : '?';
  }
  if (name.size() > kMax) out += "...(" + std::to_string(name.size()) + " bytes)";
  return out;
}

RequestLog::RequestLog(Sink sink) : sink_(std::move(sink)) {}

void RequestLog::write(const RequestRecord& r) {
  std::string line = "{\"rpc\":\"" + jsonEscaped(r.rpc) +
                     "\",\"terrain\":\"" + jsonEscaped(r.terrain) + "\",\"tiles\":" +
                     std::to_string(r.tiles) +
                     ",\"code\":" + std::to_string(static_cast<int>(r.status.error_code()));
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.4f", r.seconds);
  line += ",\"seconds\":";
  line += seconds;
  if (!r.status.ok()) line += ",\"error\":\"" + jsonEscaped(r.status.error_message(), 1024) + "\"";
  if (!r.detail.empty()) line += ",\"detail\":\"" + jsonEscaped(r.detail, 4096) + "\"";
  line += ",\"id\":" + std::to_string(r.id) + '}';
  std::lock_guard lock(mutex_);
  if (sink_) {
    sink_(line);
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  }
}

}  // namespace terralux::service
