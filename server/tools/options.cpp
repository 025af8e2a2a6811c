#include "tools/options.h"

#include <cmath>
#include <sstream>

namespace terralux::tools {

Options::Options(const std::vector<OptionSpec>& specs, int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + arg + "'");
    std::string name = arg.substr(2), value;
    const auto eq = name.find('=');
    bool inlineValue = false;
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      inlineValue = true;
    }
    const OptionSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == name) spec = &s;
    if (!spec) throw UsageError("unknown option --" + name + " (see --help)");
    if (spec->valueName.empty()) {
      if (inlineValue) throw UsageError("--" + name + " takes no value");
      values_[name] = "";
      continue;
    }
    if (!inlineValue) {
      if (i + 1 >= argc) throw UsageError("--" + name + " needs a value " + spec->valueName);
      value = argv[++i];
    }
    values_[name] = value;
    repeated_[name].push_back(value);
  }
}

std::vector<std::string> Options::all(const std::string& name) const {
  const auto it = repeated_.find(name);
  return it == repeated_.end() ? std::vector<std::string>{} : it->second;
}

std::string Options::text(const std::string& name, const std::string& fallback) const {
  const auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

std::string Options::required(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end() || it->second.empty()) throw UsageError("--" + name + " is required");
  return it->second;
}

namespace {
double parseNumber(const std::string& option, const std::string& s) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || s.empty() || !std::isfinite(v))
    throw UsageError("--" + option + ": '" + s + "' is not a number");
  return v;
}
}  // namespace

double Options::number(const std::string& name, double fallback) const {
  return has(name) ? parseNumber(name, text(name, "")) : fallback;
}

int Options::integer(const std::string& name, int fallback) const {
  if (!has(name)) return fallback;
  const double v = number(name, fallback);
  if (v != std::floor(v) || std::fabs(v) > 1e9)
    throw UsageError("--" + name + ": '" + text(name, "") + "' is not a whole number");
  return static_cast<int>(v);
}

std::vector<double> Options::numbers(const std::string& name, std::size_t count,
                                     bool allowOne) const {
  std::vector<double> out;
  std::stringstream ss(text(name, ""));
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(parseNumber(name, item));
  if (allowOne && out.size() == 1) out.assign(count, out[0]);
  if (out.size() != count)
    throw UsageError("--" + name + " needs " + std::to_string(count) +
                     " comma-separated numbers, got '" + text(name, "") + "'");
  return out;
}

std::string Options::help(const std::vector<OptionSpec>& specs) {
  std::string out;
  for (const auto& s : specs) {
    std::string left = "  --" + s.name + (s.valueName.empty() ? "" : " " + s.valueName);
    if (left.size() < 28) left.resize(28, ' ');
    out += left + " " + s.help + "\n";
  }
  return out;
}

}  // namespace terralux::tools
