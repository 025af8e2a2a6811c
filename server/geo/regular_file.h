// Files opened so that opening and reading cannot block: a FIFO, a device or a socket where
// a file was expected (in a cache folder) is refused at once, never waited on for ever
// (options::openRegularFile). Regular files only; the descriptor is closed with the object.
// Small whole files (tokens, certificates): options::readRegularFile.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace terralux::geo {

class RegularFile {
 public:
  // Opens `path` for reading without blocking (O_NONBLOCK, then fstat): nothing when it does
  // not exist or cannot be opened; `notRegular` set when it is there but not a regular file.
  static std::optional<RegularFile> open(const std::string& path, bool* notRegular = nullptr);
  RegularFile(RegularFile&& o) noexcept : fd_(o.fd_), size_(o.size_) { o.fd_ = -1; }
  RegularFile& operator=(RegularFile&&) = delete;
  RegularFile(const RegularFile&) = delete;
  ~RegularFile();

  std::size_t size() const { return size_; }
  // Reads exactly `bytes` into `out`; false at an early end or an error.
  bool read(void* out, std::size_t bytes);

 private:
  RegularFile(int fd, std::size_t size) : fd_(fd), size_(size) {}
  int fd_;
  std::size_t size_;
};

}  // namespace terralux::geo
