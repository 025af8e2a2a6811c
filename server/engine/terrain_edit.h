// Terrain edits (a crater punched by a game, a patch of new survey data) and the lighting
// geometry brought up to date by recomputing only the texels an edit can change.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/heightfield.h"
#include "engine/horizon.h"
#include "engine/lighting_geometry.h"

namespace terralux {

enum class EditMode {
  kSet,  // heights become the values (NaN makes a void, a number fills one)
  kAdd,  // the values are added (voids stay voids)
};

struct HeightEdit {
  SampleRect rect;            // inside the field
  EditMode mode = EditMode::kSet;
  std::vector<float> values;  // rect's samples row-major, or a single value for all of them
  // Throws InvalidInput unless the rectangle lies inside a width x height field and the
  // values fit it.
  void validate(int width, int height) const;
};

// The field with the edit applied, exactly as if the edited heights had been read: voids are
// NaN while editing and filled afresh afterwards. Throws InvalidInput (as validate does, and)
// when an addition would overflow a height to infinity.
Heightfield applyEdit(const Heightfield& field, const HeightEdit& edit);

// The bounding rectangle of the samples whose heights or void flags differ between two fields
// of one shape (empty when none do).
SampleRect changedSamples(const Heightfield& before, const Heightfield& after);

// 1 for every texel whose horizons (sweep, `directions` azimuths offset + k 360 / D, offset
// in radians) can depend on the samples in `dirty`: a bound that needs no horizons computed.
std::vector<std::uint8_t> texelsSeeing(const Heightfield& field, int directions,
                                       const SampleRect& dirty, double azimuthOffset = 0);

struct GeometryUpdate {
  LightingGeometry geometry;
  std::vector<std::uint8_t> changed;  // per texel: 1 where any value differs from before
  std::size_t horizonTexels = 0;      // texel-directions whose horizons were recomputed
};

// `before` (sweep horizons of a field) brought up to date for `after`, a field that differs
// from that one only inside `dirty`. Only the horizons that can see `dirty` are recomputed,
// so the result equals LightingGeometry(after, sweep horizons of after) value for value.
GeometryUpdate updateGeometry(const LightingGeometry& before, const Heightfield& after,
                              const SampleRect& dirty, const HorizonOptions& options,
                              Executor& executor);

}  // namespace terralux
