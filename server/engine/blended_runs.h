// Horizons that vary per texel in a parameter a method takes only per run (the grid offset of
// the azimuths, the cell size): the method runs at a few values of the parameter, one run at a
// time, and each texel blends the two runs that bracket its own value.
#pragma once

#include <functional>
#include <span>

#include "engine/horizon.h"

namespace terralux {

// Runs run(j) for j in [0, runs) in order and returns, per texel i and direction, the sum of
// run j's values weighted by the hat 1 - |place[i] - j| (where positive); place[i] in
// [0, runs - 1]. Voids (NaN in every run) stay NaN. The result's azimuths are run 0's.
HorizonField blendRuns(int runs, std::span<const float> place,
                       const std::function<HorizonField(int)>& run, Executor& executor);

}  // namespace terralux
