// Command-line options for all four programs (terralux-bake, terralux-server, terralux,
// terralux-view), in PDAL's manner: each option declared once, with its type, default, valid
// range and help text; every value given is parsed and checked when the command line is read,
// before any work starts; --help is written from the declarations. A wrong argument ends with
// one line naming the option and what it accepts. No dependencies beyond the standard library,
// so the server and the clients can both use it.
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace terralux::options {

// A wrong command line: the program says so in one line and exits 1, as it does for any
// other failure (docs/service.md). An invalid_argument, so that code that
// catches those for bad values catches it too.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// One number of a comma-separated list option, with its own name and range.
struct Element {
  std::string name;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool hiOpen = false;  // [lo, hi) rather than [lo, hi]
  bool whole = false;   // a whole number (a pixel count), not any finite one
};

// One option. Build it with the constructor and the setters, which say what the value is:
//   Option("directions", "D", "horizon directions").integer(4, 1024).byDefault("16")
class Option {
 public:
  enum class Kind { kFlag, kText, kChoice, kInteger, kNumber, kList };

  // name without the leading "--"; an empty valueName makes a flag (no value).
  Option(std::string name, std::string valueName, std::string help);

  // A whole number (decimal) in [lo, hi].
  Option& integer(long long lo, long long hi);
  // A finite number in [lo, hi], or [lo, hi) when hiOpen, or (lo, hi] when loOpen.
  Option& number(double lo, double hi, bool loOpen = false, bool hiOpen = false);
  // One of `names`; `what` names the family in the error ("unknown sky model 'x'").
  Option& choice(std::string what, std::vector<std::string> names);
  // "A,B,..." numbers, one per element (or one for all when allowOne).
  Option& list(std::vector<Element> elements, bool allowOne = false);
  // A list's separator instead of ',', e.g. 'x' for "WxH".
  Option& separatedBy(char separator);
  // The value when the option is not given, as it would be written; shown by --help.
  Option& byDefault(std::string value);
  Option& byDefault(double value);  // written with up to 10 significant digits
  // Said after the range when a value is out of it, e.g. "at least 4 directions".
  Option& note(std::string text);
  // May be given more than once (Options::all); otherwise the last one counts.
  Option& repeatable();

  const std::string& name() const { return name_; }
  Kind kind() const { return kind_; }
  bool isRepeatable() const { return repeatable_; }
  const std::optional<std::string>& fallback() const { return fallback_; }
  std::size_t count() const { return elements_.size(); }
  char separator() const { return separator_; }

  // Throws UsageError (one line naming the option) unless `value` is one this option accepts.
  void check(const std::string& value) const;
  // "  --name VALUE   help (in [lo, hi]; default d)"
  std::string helpLine() const;

 private:
  std::string rangeText() const;

  std::string name_, valueName_, help_;
  Kind kind_ = Kind::kText;
  double lo_ = 0, hi_ = 0;
  bool loOpen_ = false, hiOpen_ = false;
  std::string what_, note_;
  std::vector<std::string> choices_;
  std::vector<Element> elements_;
  bool allowOne_ = false, repeatable_ = false;
  char separator_ = ',';
  std::optional<std::string> fallback_;
};

class Options {
 public:
  // Parses argv[first..] against `specs`, checking every value given. Up to maxPositional
  // arguments not starting with "--" are kept (positional()); throws UsageError for an unknown
  // option, a missing or bad value, a repeated single option's bad value or a stray argument.
  Options(const std::vector<Option>& specs, int argc, char** argv, int first,
          std::size_t maxPositional = 0);

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  const std::vector<std::string>& positional() const { return positional_; }
  // Every value given for a repeatable option, in order.
  std::vector<std::string> all(const std::string& name) const;
  // The value given, else the declared default, else `fallback`.
  std::string text(const std::string& name, const std::string& fallback = "") const;
  std::string required(const std::string& name) const;
  double number(const std::string& name, double fallback = 0) const;
  long long integer(const std::string& name, long long fallback = 0) const;
  // A list option's numbers (one per element; a single number repeated when allowOne).
  std::vector<double> numbers(const std::string& name) const;

  static std::string help(const std::vector<Option>& specs);

 private:
  const Option& spec(const std::string& name) const;
  std::optional<std::string> value(const std::string& name) const;

  std::map<std::string, const Option*> specs_;
  std::map<std::string, std::string> values_;  // the last value of each option
  std::map<std::string, std::vector<std::string>> repeated_;
  std::vector<std::string> positional_;
};

// The most worker threads any program starts: 4 per hardware thread (at least 4). More only
// costs memory and scheduling (--workers 100000 once made 32,312 threads).
long long maxThreads();

// A descriptor of `path` opened for reading without blocking (O_NONBLOCK, then fstat), or -1:
// not there or unreadable, or (`notRegular` set) a FIFO, a device or a socket, which a plain
// open or read would wait on for ever. Its size in `size`.
int openRegularFile(const std::string& path, bool* notRegular = nullptr,
                    std::size_t* size = nullptr);
// A whole small file (a token, a PEM certificate) opened that way, or a UsageError naming
// --`option`, the file and what is wrong: missing, not a regular file, over `maxBytes`.
std::string readRegularFile(const std::string& option, const std::string& path,
                            std::size_t maxBytes = std::size_t{1} << 20);

// What a TLS file given to --`option` holds: `pem` unless it has a PEM block of that kind
// ("CERTIFICATE", or "PRIVATE KEY" for any key type), when it throws a UsageError naming the
// option, the file and what was expected, before any connection is tried on it.
void requirePem(const std::string& option, const std::string& path, const std::string& pem,
                const std::string& kind);

// Prints "program: error: what" on one line (any newline in `what` becomes a space) and
// returns rc, for main's catch clauses.
int fail(const char* program, const char* what, int rc);

}  // namespace terralux::options
