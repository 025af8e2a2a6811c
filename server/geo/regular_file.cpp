#include "geo/regular_file.h"

#include <unistd.h>

#include <cerrno>

#include "common/options.h"

namespace terralux::geo {

std::optional<RegularFile> RegularFile::open(const std::string& path, bool* notRegular) {
  std::size_t size = 0;
  const int fd = options::openRegularFile(path, notRegular, &size);
  if (fd < 0) return std::nullopt;
  return RegularFile(fd, size);
}

RegularFile::~RegularFile() {
  if (fd_ >= 0) ::close(fd_);
}

bool RegularFile::read(void* out, std::size_t bytes) {
  auto* p = static_cast<char*>(out);
  while (bytes > 0) {
    const ssize_t n = ::read(fd_, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace terralux::geo
