#include "lighting_names.h"

#include <stdexcept>
#include <utility>

namespace terralux::client {

namespace {

template <class E>
using Table = std::vector<std::pair<std::string, E>>;

const Table<v1::SkyModel>& skies() {
  static const Table<v1::SkyModel> t = {{"uniform", v1::SKY_MODEL_UNIFORM},
                                        {"overcast", v1::SKY_MODEL_OVERCAST},
                                        {"clear", v1::SKY_MODEL_CLEAR}};
  return t;
}

const Table<v1::Interreflection>& interreflections() {
  static const Table<v1::Interreflection> t = {
      {"none", v1::INTERREFLECTION_NONE},
      {"neighbourhood", v1::INTERREFLECTION_NEIGHBOURHOOD},
      {"local", v1::INTERREFLECTION_LOCAL}};
  return t;
}

const Table<v1::SunHorizon>& sunHorizons() {
  static const Table<v1::SunHorizon> t = {{"own", v1::SUN_HORIZON_OWN},
                                          {"interpolated", v1::SUN_HORIZON_INTERPOLATED}};
  return t;
}

template <class E>
std::vector<std::string> namesOf(const Table<E>& t) {
  std::vector<std::string> out;
  for (const auto& [name, value] : t) out.push_back(name);
  return out;
}

template <class E>
E lookup(const Table<E>& t, const std::string& name, const char* what) {
  for (const auto& [n, value] : t)
    if (n == name) return value;
  throw std::invalid_argument(std::string("unknown ") + what + " '" + name + "'");
}

}  // namespace

const std::vector<std::string>& skyNames() {
  static const std::vector<std::string> n = namesOf(skies());
  return n;
}

const std::vector<std::string>& interreflectionNames() {
  static const std::vector<std::string> n = namesOf(interreflections());
  return n;
}

const std::vector<std::string>& sunHorizonNames() {
  static const std::vector<std::string> n = namesOf(sunHorizons());
  return n;
}

v1::SkyModel skyFromName(const std::string& name) { return lookup(skies(), name, "sky model"); }

v1::SunHorizon sunHorizonFromName(const std::string& name) {
  return lookup(sunHorizons(), name, "sun horizon");
}

v1::Interreflection interreflectionFromName(const std::string& name) {
  return lookup(interreflections(), name, "interreflection");
}

}  // namespace terralux::client
