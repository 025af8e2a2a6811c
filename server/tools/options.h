// Command-line options declared in one place, with help text, parsed and checked before any
// work starts. A wrong argument ends with one line naming it.
#pragma once

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace terralux::tools {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;       // without the leading "--"
  std::string valueName;  // empty for a flag
  std::string help;
};

class Options {
 public:
  // Parses argv[first..] against `specs`; throws UsageError for an unknown option, a
  // missing value or a stray argument.
  Options(const std::vector<OptionSpec>& specs, int argc, char** argv, int first);

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  // Every value given for a repeatable option, in order.
  std::vector<std::string> all(const std::string& name) const;
  std::string text(const std::string& name, const std::string& fallback) const;
  std::string required(const std::string& name) const;
  double number(const std::string& name, double fallback) const;
  int integer(const std::string& name, int fallback) const;
  // "A,B[,C...]" as numbers; exactly `count` of them, or 1 repeated when allowOne.
  std::vector<double> numbers(const std::string& name, std::size_t count, bool allowOne) const;

  static std::string help(const std::vector<OptionSpec>& specs);

 private:
  std::map<std::string, std::string> values_;  // the last value of each option
  std::map<std::string, std::vector<std::string>> repeated_;
};

}  // namespace terralux::tools
