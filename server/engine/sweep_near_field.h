// Internal: the sweep's near field, marched exactly along each texel's own ray, and the
// per-row finish that joins it to the far field of the lines (horizon_sweep.cpp).
#pragma once

#include <cmath>
#include <limits>
#include <span>
#include <vector>

// The kernels come in builds of the same source: portable, and with AVX2 where GCC or clang
// can target it (the per-texel finish with AVX-512 too); each runs where the CPU has it
// (__builtin_cpu_supports). None contracts a * b + c into FMA (the portable and AVX2 targets
// have none; sweep_near_field.cpp is compiled -ffp-contract=off for the AVX-512 one) and sqrt
// is IEEE in all, so all round alike and give the same bits (sweep_kernels_test.cpp).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define TERRALUX_SWEEP_AVX2 1
#else
#define TERRALUX_SWEEP_AVX2 0
#endif

namespace terralux::detail {

// Major-axis steps marched exactly per texel; the lines' hulls supply what lies beyond. The
// far field's blend of two lines errs by about their sideways offset over the distance, so
// the march's length sets the tail: 16 rather than 8 took p95 on N46E008 from 0.154 to 0.091
// degrees (bench/horizon_tail, docs/accuracy-and-speed.md).
inline constexpr int kSweepNearSteps = 16;
// Steps over which the march also takes each cell's parabola top. A top rises above its two
// kinks by a height that shrinks as the ray leaves the texel, and it costs four times a kink:
// tops out to 16 steps took p95 on N46E008 only 0.008 lower than tops out to 8, for 15 % of
// the sweep's time. The far field's hulls take none either.
inline constexpr int kSweepPeakSteps = 8;
// Where the lines run through the texels (axis directions, m = 0, and diagonals, m = +-1)
// a texel's far field is its own line's, with nothing blended: its march need only reach
// as far as the parabola tops, and along an axis, where the surface is linear between
// samples, there are none: one step, and the line's hull is the rest.
inline int sweepNearSteps(double m) {
  if (m == 0) return 1;
  return std::fabs(m) == 1 ? kSweepPeakSteps : kSweepNearSteps;
}
// Where two lines are blended, rows whose rays leave the grid sideways within this many
// steps are marched all the way to the edge instead: the lines either side run on inside the
// grid and see farther than the ray can (sweep_near_field.cpp, cutAtEdge).
inline constexpr int kSweepEdgeSteps = 64;

// The near field of a texel, as a stencil: for an integer row b the ray b + m j meets the
// same row offsets with the same weights at every column, so each sample is a fixed blend of
// two grid values at fixed offsets from the texel.
struct NearStencil {
  // A kink of the bilinear surface along the ray: where it crosses a column or a row line.
  struct Tap {
    int da, db;         // offset of the first value (major, minor)
    int dbSecond;       // minor offset of the second value (same column, or next column)
    bool alongMajor;    // second value at (da + 1, db) instead of (da, db + 1)
    float w;            // weight of the second value
    float invDistance;  // 1 / distance (metres)
    float drop;         // drop * distance: the curvature term of the slope
    float distance;     // metres
  };
  // The ray between two successive taps, inside one grid cell, where the bilinear surface
  // along it is a parabola (its twist times m / step^2): a ridge running diagonally through
  // the cell rises above both taps, and the exact horizon sees its top.
  struct Segment {
    int from, to;             // the taps at its ends
    int da, db;               // the cell's lower corner (major, minor)
    float twistScale;         // m / step^2: the parabola's coefficient per unit of twist
    float d1, d2, invLength;  // the taps' distances (metres), 1 / (d2 - d1)
  };
  // The taps whose heights the parabola tops read are kept per chunk of texels: no more
  // than two taps a step (a crossing and a column), tops over at most kSweepNearSteps + 1.
  static constexpr int kMaxTopTaps = 2 * (kSweepNearSteps + 1);
  std::vector<Tap> taps;
  std::vector<Segment> segments;  // the first ones, between successive taps
  int reach = 0;                  // largest major offset
  int minDb = 0, maxDb = 0;       // minor offsets touched
};

// `steps` major steps of the ray, and only the taps within `reach` metres of the texel; the
// parabola tops over the first `peakSteps` of them.
NearStencil nearStencil(double m, double step, double drop, int steps = kSweepNearSteps,
                        double reach = std::numeric_limits<double>::infinity(),
                        int peakSteps = kSweepPeakSteps);

// The leading taps (and their tops) of `st` whose rows lie on a grid of nb rows from row b:
// the whole ray within the grid when it leaves sideways within the stencil. Empty (no taps)
// when it does not leave, so that row keeps its far field.
NearStencil cutAtEdge(const NearStencil& st, int b, int nb);

// One row b of the (a, b) grid, columns [aBegin, aEnd): the angle of the larger of the near
// field's slope and the far field's (fromBelow / fromAbove: what the lines either side see,
// blended by the texel's distance to them; none when farField is false, where the stencil
// is the whole ray), in the build given.
enum class FinishKernel { kPortable, kAvx2, kAvx512 };
void finishSweepRow(FinishKernel kernel, const float* grid, const float* fromBelow,
                    const float* fromAbove, int na, int nb, int b, double m, double step,
                    double drop, const NearStencil& stencil, bool farField, int aBegin, int aEnd,
                    std::vector<float>& best, std::span<float> out);

// The largest slope (z(d) - z0) / d - drop d over the open part of a ray between distances
// d1 < d2 (invLength = 1 / (d2 - d1)) where the terrain along it is the parabola through
// (d1, z1) and (d2, z2) with coefficient c of d^2, seen from height z0 at d = 0;
// -infinity where the largest is at an end (the ends are samples already). With
// K = c - drop the slope is A / d + B + K d, whose interior maximum B - 2 sqrt(A K) lies at
// d = sqrt(A / K) when K d2^2 < A < K d1^2 (which needs K < 0). No branch: it vectorises.
template <class Real>
[[gnu::always_inline]] inline Real parabolaPeakSlope(Real d1, Real z1, Real d2, Real z2,
                                                     Real invLength, Real c, Real z0, Real drop) {
  const Real chord = (z2 - z1) * invLength;
  const Real k = c - drop;
  const Real b = chord - c * (d1 + d2);
  const Real a = z1 - z0 - chord * d1 + c * d1 * d2;
  const bool inside = (a < k * d1 * d1) & (a > k * d2 * d2);  // & not &&: no branch
  const Real ak = a * k;
  const Real peak = b - 2 * std::sqrt(ak > 0 ? ak : Real(0));
  return inside ? peak : -std::numeric_limits<Real>::infinity();
}

}  // namespace terralux::detail
