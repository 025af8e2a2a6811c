// The engine's one error type.
#pragma once

#include <stdexcept>

namespace terralux {

// Thrown for input the engine cannot work with; the message names the problem.
class InvalidInput : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace terralux
