// The lighting states of one GetSkyTable series (a day in steps, or a turn of the sun) and the
// state at any point between them, so that the time of day runs on the client with no call.
#pragma once

#include <vector>

#include "gpu_relight.h"
#include "terralux/v1/terralux.pb.h"

namespace terralux::render {

class SkyStates {
 public:
  // Throws std::runtime_error for a table without states or with sizes that do not agree.
  explicit SkyStates(v1::SkyTable table);
  // Where a state lies: UTC seconds for a series of times, else the sun's azimuth (degrees,
  // unwrapped along the series).
  double first() const { return positions_.front(); }
  double last() const { return positions_.back(); }
  bool covers(double position) const { return position >= first() && position <= last(); }
  // The state at `position` (clamped to the series), linear between the two states around it.
  RelightState at(double position) const;
  const v1::SkyTable& table() const { return table_; }

 private:
  v1::SkyTable table_;
  std::vector<double> positions_;
};

}  // namespace terralux::render
