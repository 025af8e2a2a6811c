// The names the client programs give the API's lighting enums (--sky, --interreflection,
// --sun-horizon) and
// the lighting defaults they share: one map each, used by terralux and terralux-view.
#pragma once

#include <string>
#include <vector>

#include "terralux/v1/defaults.h"  // kDefaultExposure
#include "terralux/v1/terralux.pb.h"

namespace terralux::client {

// The names, in the order --help lists them.
const std::vector<std::string>& skyNames();              // uniform, overcast, clear
const std::vector<std::string>& interreflectionNames();  // none, neighbourhood, local
const std::vector<std::string>& sunHorizonNames();       // own, interpolated

// Name to enum; std::invalid_argument for a name not in the lists above.
v1::SkyModel skyFromName(const std::string& name);
v1::Interreflection interreflectionFromName(const std::string& name);
v1::SunHorizon sunHorizonFromName(const std::string& name);

}  // namespace terralux::client
