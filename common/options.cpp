#include "options.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <thread>

namespace terralux::options {

namespace {

std::string shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// The whole of `s` as a finite number, or nothing.
std::optional<double> parseNumber(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long long> parseInteger(const std::string& s) {
  long long v = 0;
  const char* first = s.data() + (s.size() > 1 && s[0] == '+' ? 1 : 0);
  const auto [end, ec] = std::from_chars(first, s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

std::vector<std::string> split(const std::string& s, char separator) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, separator);) out.push_back(item);
  if (!s.empty() && s.back() == separator) out.push_back("");
  return out;
}

std::string interval(double lo, double hi, bool loOpen, bool hiOpen) {
  std::string out(loOpen ? "(" : "[");
  out += shortest(lo) + ", " + shortest(hi);
  return out += hiOpen ? ")" : "]";
}

}  // namespace

Option::Option(std::string name, std::string valueName, std::string help)
    : name_(std::move(name)), valueName_(std::move(valueName)), help_(std::move(help)) {
  kind_ = valueName_.empty() ? Kind::kFlag : Kind::kText;
}

Option& Option::integer(long long lo, long long hi) {
  kind_ = Kind::kInteger;
  lo_ = static_cast<double>(lo);
  hi_ = static_cast<double>(hi);
  return *this;
}

Option& Option::number(double lo, double hi, bool loOpen, bool hiOpen) {
  kind_ = Kind::kNumber;
  lo_ = lo, hi_ = hi, loOpen_ = loOpen, hiOpen_ = hiOpen;
  return *this;
}

Option& Option::choice(std::string what, std::vector<std::string> names) {
  kind_ = Kind::kChoice;
  what_ = std::move(what);
  choices_ = std::move(names);
  return *this;
}

Option& Option::list(std::vector<Element> elements, bool allowOne) {
  kind_ = Kind::kList;
  elements_ = std::move(elements);
  allowOne_ = allowOne;
  return *this;
}

Option& Option::separatedBy(char separator) {
  separator_ = separator;
  return *this;
}

Option& Option::byDefault(std::string value) {
  fallback_ = std::move(value);
  return *this;
}

Option& Option::byDefault(double value) { return byDefault(shortest(value)); }

Option& Option::note(std::string text) {
  note_ = std::move(text);
  return *this;
}

Option& Option::repeatable() {
  repeatable_ = true;
  return *this;
}

std::string Option::rangeText() const {
  switch (kind_) {
    case Kind::kInteger:
    case Kind::kNumber:
      return std::isinf(lo_) && std::isinf(hi_) ? "" : interval(lo_, hi_, loOpen_, hiOpen_);
    case Kind::kChoice: {
      std::string known;
      for (const auto& c : choices_) known += (known.empty() ? "" : ", ") + c;
      return known;
    }
    case Kind::kList: {
      std::string out;
      for (const auto& e : elements_)
        out += (out.empty() ? "" : ", ") + e.name +
               (std::isinf(e.lo) && std::isinf(e.hi) ? "" : " in " + interval(e.lo, e.hi, false, e.hiOpen));
      return out;
    }
    default: return "";
  }
}

void Option::check(const std::string& value) const {
  const std::string opt = "--" + name_;
  const std::string why = note_.empty() ? "" : " (" + note_ + ")";
  auto outside = [&](double v, double lo, double hi, bool loOpen, bool hiOpen) {
    return !(loOpen ? v > lo : v >= lo) || !(hiOpen ? v < hi : v <= hi);
  };
  switch (kind_) {
    case Kind::kFlag:
    case Kind::kText: return;
    case Kind::kChoice:
      for (const auto& c : choices_)
        if (c == value) return;
      throw UsageError(opt + ": unknown " + what_ + " '" + value + "' (known: " + rangeText() + ")");
    case Kind::kInteger: {
      const auto v = parseInteger(value);
      if (!v) throw UsageError(opt + ": '" + value + "' is not a whole number");
      if (outside(static_cast<double>(*v), lo_, hi_, false, false))
        throw UsageError(opt + ": " + value + " is out of range " + rangeText() + why);
      return;
    }
    case Kind::kNumber: {
      const auto v = parseNumber(value);
      if (!v) throw UsageError(opt + ": '" + value + "' is not a number");
      if (outside(*v, lo_, hi_, loOpen_, hiOpen_))
        throw UsageError(opt + ": " + value + " is out of range " + rangeText() + why);
      return;
    }
    case Kind::kList: {
      const auto items = split(value, separator_);
      if (!(items.size() == elements_.size() || (allowOne_ && items.size() == 1)))
        throw UsageError(opt + " needs " + std::to_string(elements_.size()) +
                         (separator_ == ',' ? std::string(" comma-separated numbers")
                                            : std::string(" numbers separated by '") + separator_ + "'") +
                         " (" + rangeText() + "), got '" + value + "'");
      for (std::size_t i = 0; i < items.size(); ++i) {
        const Element& e = elements_[i];
        std::optional<double> v = parseNumber(items[i]);
        if (e.whole && !parseInteger(items[i])) v.reset();
        if (!v)
          throw UsageError(opt + ": " + e.name + " '" + items[i] + "' is not a " +
                           (e.whole ? "whole number" : "number"));
        if (outside(*v, e.lo, e.hi, false, e.hiOpen))
          throw UsageError(opt + ": " + e.name + " " + items[i] + " is out of range " +
                           interval(e.lo, e.hi, false, e.hiOpen) + why);
      }
      return;
    }
  }
}

std::string Option::helpLine() const {
  std::string left = "  --" + name_ + (valueName_.empty() ? "" : " " + valueName_);
  if (left.size() < 30) left.resize(30, ' ');
  std::string facts;
  const std::string range = rangeText();
  if (!range.empty()) facts = (kind_ == Kind::kChoice ? "one of " : kind_ == Kind::kList ? "" : "in ") + range;
  if (fallback_) facts += (facts.empty() ? "" : "; ") + ("default " + *fallback_);
  if (repeatable_) facts += (facts.empty() ? "" : "; ") + std::string("repeatable");
  return left + " " + help_ + (facts.empty() ? "" : " (" + facts + ")") + "\n";
}

Options::Options(const std::vector<Option>& specs, int argc, char** argv, int first,
                 std::size_t maxPositional) {
  for (const auto& s : specs) specs_[s.name()] = &s;
  for (int i = first; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) {
      if (positional_.size() >= maxPositional)
        throw UsageError("unexpected argument '" + arg + "'");
      positional_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2), value;
    const auto eq = name.find('=');
    const bool inlineValue = eq != std::string::npos;
    if (inlineValue) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const auto it = specs_.find(name);
    if (it == specs_.end()) throw UsageError("unknown option --" + name + " (see --help)");
    const Option& spec = *it->second;
    if (spec.kind() == Option::Kind::kFlag) {
      if (inlineValue) throw UsageError("--" + name + " takes no value");
      values_[name] = "";
      continue;
    }
    if (!inlineValue) {
      if (i + 1 >= argc) throw UsageError("--" + name + " needs a value");
      value = argv[++i];
    }
    spec.check(value);
    values_[name] = value;
    repeated_[name].push_back(value);
  }
}

const Option& Options::spec(const std::string& name) const {
  const auto it = specs_.find(name);
  if (it == specs_.end()) throw std::logic_error("option --" + name + " is not declared");
  return *it->second;
}

std::optional<std::string> Options::value(const std::string& name) const {
  const Option& s = spec(name);
  const auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  return s.fallback();
}

std::vector<std::string> Options::all(const std::string& name) const {
  spec(name);
  const auto it = repeated_.find(name);
  return it == repeated_.end() ? std::vector<std::string>{} : it->second;
}

std::string Options::text(const std::string& name, const std::string& fallback) const {
  return value(name).value_or(fallback);
}

std::string Options::required(const std::string& name) const {
  const auto v = value(name);
  if (!v || v->empty()) throw UsageError("--" + name + " is required");
  return *v;
}

double Options::number(const std::string& name, double fallback) const {
  const auto v = value(name);
  return v ? parseNumber(*v).value_or(fallback) : fallback;
}

long long Options::integer(const std::string& name, long long fallback) const {
  const auto v = value(name);
  return v ? parseInteger(*v).value_or(fallback) : fallback;
}

std::vector<double> Options::numbers(const std::string& name) const {
  const Option& s = spec(name);
  std::vector<double> out;
  for (const auto& item : split(text(name), s.separator())) out.push_back(parseNumber(item).value_or(0));
  if (out.size() == 1 && s.count() > 1) out.assign(s.count(), out[0]);
  if (out.size() != s.count()) throw UsageError("--" + name + " is required");
  return out;
}

std::string Options::help(const std::vector<Option>& specs) {
  std::string out;
  for (const auto& s : specs) out += s.helpLine();
  return out;
}

long long maxThreads() {
  return 4 * std::max(1LL, static_cast<long long>(std::thread::hardware_concurrency()));
}

int openRegularFile(const std::string& path, bool* notRegular, std::size_t* size) {
  if (notRegular) *notRegular = false;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return -1;
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    if (notRegular) *notRegular = true;
    ::close(fd);
    return -1;
  }
  if (size) *size = static_cast<std::size_t>(st.st_size);
  return fd;
}

std::string readRegularFile(const std::string& option, const std::string& path,
                            std::size_t maxBytes) {
  bool notRegular = false;
  std::size_t size = 0;
  const int fd = openRegularFile(path, &notRegular, &size);
  if (fd < 0)
    throw UsageError("--" + option + ": " + path +
                     (notRegular ? ": not a regular file" : ": cannot read: " + std::string(std::strerror(errno))));
  std::string text(std::min(size, maxBytes + 1), '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (size > maxBytes)
    throw UsageError("--" + option + ": " + path + ": " + std::to_string(size) +
                     " bytes, more than the " + std::to_string(maxBytes) + " expected");
  text.resize(got);
  return text;
}

void requirePem(const std::string& option, const std::string& path, const std::string& pem,
                const std::string& kind) {
  // Any BEGIN line of the kind: "-----BEGIN CERTIFICATE-----", "-----BEGIN EC PRIVATE KEY-----"
  // after "-----BEGIN EC PARAMETERS-----", a bundle whose first block is another type.
  for (auto begin = pem.find("-----BEGIN "); begin != std::string::npos;
       begin = pem.find("-----BEGIN ", begin + 1)) {
    const auto lineEnd = pem.find('\n', begin);
    const std::string line = pem.substr(begin, lineEnd == std::string::npos ? std::string::npos
                                                                           : lineEnd - begin);
    if (line.find(kind) != std::string::npos && line.find("-----", 11) != std::string::npos) return;
  }
  throw UsageError("--" + option + ": " + path + " is not a PEM file with a " + kind +
                   " (no '-----BEGIN ..." + kind + "-----' line)");
}

int fail(const char* program, const char* what, int rc) {
  std::string line = what;
  for (char& c : line)
    if (c == '\n' || c == '\r') c = ' ';
  while (!line.empty() && line.back() == ' ') line.pop_back();
  std::fprintf(stderr, "%s: error: %s\n", program, line.c_str());
  return rc;
}

}  // namespace terralux::options
