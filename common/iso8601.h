// The one ISO 8601 parser (terralux-bake, terralux-server through geo::parseIso8601, and
// terralux-view). Standard library only, beside the options that read times.
#pragma once

#include <string>

namespace terralux::options {

// YYYY-MM-DDTHH:MM[:SS[.fff]] followed by Z or +HH:MM / -HH:MM (a time without an offset is
// refused), as seconds since 1970-01-01T00:00:00Z (leap seconds excluded, as POSIX). Throws
// std::invalid_argument naming the problem.
double parseIso8601(const std::string& text);
// The whole second at or before `unixSeconds` as "YYYY-MM-DDTHH:MM:SSZ".
std::string formatIso8601(double unixSeconds);

}  // namespace terralux::options
