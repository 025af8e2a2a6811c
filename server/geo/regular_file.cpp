#include "geo/regular_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace terralux::geo {

std::optional<RegularFile> RegularFile::open(const std::string& path, bool* notRegular) {
  if (notRegular) *notRegular = false;
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    if (notRegular) *notRegular = true;
    ::close(fd);
    return std::nullopt;
  }
  return RegularFile(fd, static_cast<std::size_t>(st.st_size));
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

std::string readRegularFile(const std::string& path, std::size_t maxBytes) {
  bool notRegular = false;
  std::optional<RegularFile> f = RegularFile::open(path, &notRegular);
  if (!f)
    throw std::runtime_error(path + (notRegular ? ": not a regular file"
                                                : ": cannot read: " + std::string(std::strerror(errno))));
  if (f->size() > maxBytes)
    throw std::runtime_error(path + ": " + std::to_string(f->size()) + " bytes, more than the " +
                             std::to_string(maxBytes) + " expected");
  std::string text(f->size(), '\0');
  if (!f->read(text.data(), text.size())) throw std::runtime_error(path + ": cannot read it whole");
  return text;
}

}  // namespace terralux::geo
