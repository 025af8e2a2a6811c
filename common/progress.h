// Progress of long work on stderr, for every program: on a terminal one line rewritten in
// place ("\r"), elsewhere (a log file, a pipe, a container's log) one line per update, so that
// logs never hold "1/4 tilesterralux: 2/4 tiles". Standard library only (terralux_common).
#pragma once

#include <cstdio>
#include <string>

namespace terralux::options {

class Progress {
 public:
  // `program` prefixes every line ("terralux"); in place only when `out` is a terminal.
  explicit Progress(std::string program, std::FILE* out = stderr);
  // The same, deciding in place or not explicitly (tests).
  Progress(std::string program, std::FILE* out, bool inPlace);
  ~Progress() { done(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // "program: text": rewrites the line on a terminal, else a line of its own.
  void update(const std::string& text);
  // Ends the line being rewritten, if any (the next output starts on a line of its own).
  void done();

 private:
  std::string program_;
  std::FILE* out_;
  bool inPlace_;
  bool open_ = false;  // an in-place line without its newline yet
};

}  // namespace terralux::options
