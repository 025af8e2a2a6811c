// Internal: the upper convex hulls that the sweep keeps along each line, and the tangent
// search from a viewpoint nearer than all of their points.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace terralux::detail {

// The slope of nothing seen.
inline constexpr float kNoHorizonSlope = -std::numeric_limits<float>::infinity();

// The tangent from a viewpoint nearer than every point of an upper convex hull: the slope to
// successive hull points, nearest first, is unimodal, so with farther(p) = "point p + 1 is
// seen at least as high as point p" (true, then false) the answer is the first p in [0, last]
// where it fails. A few points are walked one by one (most tangents are near), then in
// doubling strides and by bisection (a valley's tangent to a far ridge passes hundreds).
template <class Farther>
[[gnu::always_inline]] inline int tangentStep(int last, Farther&& farther) {
  constexpr int kLinearSteps = 4;
  int p = 0;
  for (int n = 0; n < kLinearSteps && p < last && farther(p); ++n) ++p;
  if (p >= last || !farther(p)) return p;
  // farther(q) holds for every q < lo; the answer is the smallest q with !farther(q), or last.
  int lo = p + 1, hi = last;
  for (int stride = 1;; stride *= 2) {
    const int q = lo + (stride - 1);
    if (q >= last) break;
    if (!farther(q)) {
      hi = q;
      break;
    }
    lo = q + 1;
  }
  while (lo < hi) {
    const int mid = lo + (hi - lo) / 2;
    if (farther(mid))
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

// Upper convex hull of (s, z) points, s decreasing as points are added.
class SweepHull {
 public:
  explicit SweepHull(std::size_t capacity) : s_(capacity), z_(capacity) {}
  void clear() { top_ = -1; }
  std::size_t capacity() const { return s_.size(); }

  // Adds (s, z), s smaller than every point so far. Points below the chord from the new
  // point to a farther one can never be a horizon again, so they are popped for good.
  void push(double s, double z) {
    while (top_ > 0 && (z_[top_ - 1] - z) * (s_[top_] - s) >= (z_[top_] - z) * (s_[top_ - 1] - s))
      --top_;
    ++top_;
    s_[top_] = s;
    z_[top_] = z;
  }

  // The largest slope from (sq, zq), sq smaller than every point, to any point, and 1 / the
  // distance to that point; false (and nothing set) if the hull is empty.
  bool bestSlope(double sq, double zq, double& slope, double& inverse) const {
    if (top_ < 0) return false;
    const int i = top_ - tangentStep(top_, [&](int p) {
                    const int k = top_ - p;  // point p from the nearest, k - 1 the next farther
                    return (z_[k - 1] - zq) * (s_[k] - sq) >= (z_[k] - zq) * (s_[k - 1] - sq);
                  });
    inverse = 1 / (s_[i] - sq);
    slope = (z_[i] - zq) * inverse;
    return true;
  }

 private:
  std::vector<double> s_, z_;
  int top_ = -1;
};

// Upper convex hull of points appended in increasing s, each append undoable (latest
// first): the far part of a radius-limited window, which shrinks from its far end.
class SweepPrefixHull {
 public:
  explicit SweepPrefixHull(std::size_t capacity) : s_(capacity), z_(capacity), undo_(capacity) {}
  void clear() { top_ = -1, n_ = 0; }
  std::size_t capacity() const { return s_.size(); }
  bool empty() const { return n_ == 0; }
  double lastS() const { return undo_[n_ - 1].appended; }  // the farthest point still in

  // Adds (s, z), s larger than every point so far; the last points, on or below the chord
  // from the one before them to the new point, leave the hull until the append is undone.
  void append(double s, double z) {
    int t = top_;
    while (t > 0 && (z_[t] - z_[t - 1]) * (s - s_[t - 1]) <= (z - z_[t - 1]) * (s_[t] - s_[t - 1]))
      --t;
    ++t;
    undo_[n_++] = {top_, s_[t], z_[t], s};
    s_[t] = s;
    z_[t] = z;
    top_ = t;
  }
  void undo() {
    const Undo& u = undo_[--n_];
    s_[top_] = u.s;
    z_[top_] = u.z;
    top_ = u.top;
  }

  // As SweepHull::bestSlope; here the nearest point is the first.
  bool bestSlope(double sq, double zq, double& slope, double& inverse) const {
    if (top_ < 0) return false;
    const int i = tangentStep(top_, [&](int k) {
      return (z_[k + 1] - zq) * (s_[k] - sq) >= (z_[k] - zq) * (s_[k + 1] - sq);
    });
    inverse = 1 / (s_[i] - sq);
    slope = (z_[i] - zq) * inverse;
    return true;
  }

 private:
  struct Undo {
    int top;
    double s, z;      // what the append overwrote
    double appended;  // the s it appended
  };
  std::vector<double> s_, z_;
  std::vector<Undo> undo_;
  int top_ = -1, n_ = 0;
};

}  // namespace terralux::detail
