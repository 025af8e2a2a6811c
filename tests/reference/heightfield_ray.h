// Exact ray intersection with the bilinear surface of a heightfield: the geometry of the
// Monte Carlo reference renderer (path_tracer.h). A reference, kept out of the service.
#pragma once

#include <vector>

#include "engine/heightfield.h"

namespace terralux::reference {

// A point or direction in the heightfield's metric frame: x east, y north (sample (col, row)
// at x = col dx, y = -row dy), z up, metres.
struct Point3 {
  double x = 0, y = 0, z = 0;
};

struct RayHit {
  bool hit = false;
  Point3 position;  // on the bilinear surface (when hit)
  Point3 normal;    // unit normal of the bilinear patch there (when hit)
};

// The surface is bilinear in each cell between four samples; outside the grid there is no
// terrain (a ray that leaves it escapes). Intersections are exact: along a ray the bilinear
// height is a quadratic in the distance, solved per cell crossed (a DDA over cells, skipping
// cells whose highest corner lies below the ray).
class HeightfieldRay {
 public:
  explicit HeightfieldRay(const Heightfield& field);

  // First intersection of the ray origin + t dir (dir a unit vector) with t in [tMin, inf).
  // tMin lets a receiver skip its own cell (docs/design.md: terrain is seen from the first grid
  // line the ray crosses).
  RayHit trace(const Point3& origin, const Point3& dir, double tMin) const;

  // The distance along dir (unit) at which a ray from sample (col, row) crosses its first
  // column line or row line: min(dx / |dir.x|, dy / |dir.y|); infinity for a vertical ray.
  double firstGridLine(const Point3& dir) const;

  // Surface height and the patch's unit normal at metric (x, y) inside the grid.
  double height(double x, double y) const;
  Point3 normal(double x, double y) const;

  const Heightfield& field() const { return field_; }

 private:
  const Heightfield& field_;
  std::vector<float> cellMax_;  // highest corner of each cell, (width - 1) x (height - 1)
  double maxHeight_ = 0;
};

}  // namespace terralux::reference
