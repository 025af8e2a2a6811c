#include "progress.h"

#include <unistd.h>

namespace terralux::options {

Progress::Progress(std::string program, std::FILE* out)
    : Progress(std::move(program), out, isatty(fileno(out)) != 0) {}

Progress::Progress(std::string program, std::FILE* out, bool inPlace)
    : program_(std::move(program)), out_(out), inPlace_(inPlace) {}

void Progress::update(const std::string& text) {
  if (inPlace_) {
    // Clears what a longer previous text left at the end of the line.
    std::fprintf(out_, "\r%s: %s\033[K", program_.c_str(), text.c_str());
    open_ = true;
  } else {
    std::fprintf(out_, "%s: %s\n", program_.c_str(), text.c_str());
  }
  std::fflush(out_);
}

void Progress::done() {
  if (!open_) return;
  std::fputc('\n', out_);
  std::fflush(out_);
  open_ = false;
}

}  // namespace terralux::options
