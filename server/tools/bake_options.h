// terralux-bake's options (options.h specs) and its usage line.
#pragma once

#include <vector>

#include "common/options.h"

namespace terralux::tools {

// Every option of every command, with its range: all are checked before any work.
const std::vector<options::Option>& optionSpecs();
extern const char* const kUsage;

}  // namespace terralux::tools
