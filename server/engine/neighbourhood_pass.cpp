// lightWithNeighbourhood (interreflection.h): direct light and the neighbourhood bounce in one
// pass over the rows, so that the lightmap is written once and the window sums are made from
// rows still in cache (the two-pass addInterreflection streams 16 bytes per texel of row sums
// through memory twice).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <span>
#include <vector>

#include "engine/interreflection.h"
#include "engine/math.h"

namespace terralux {

namespace {

typedef double Sums __attribute__((vector_size(32)));  // r, g, b, count

// Window sums along row y of its direct light `row`: lanes r, g, b, count of valid texels,
// over columns [x - radius, x + radius] clipped to the row (running sums in double).
TERRALUX_AVX2_CLONES
void rowWindowSums(const LightingGeometry& g, int y, const Rgb* row, int radius, float* sums) {
  const int w = g.width;
  const std::uint8_t* voids = g.voids.data() + static_cast<std::size_t>(y) * w;
  // (by reference: a lambda returning a 32-byte vector would change the ABI without AVX)
  auto value = [&](int x, Sums& v) {
    v = x < 0 || x >= w || voids[x] ? Sums{0, 0, 0, 0} : Sums{row[x].r, row[x].g, row[x].b, 1};
  };
  Sums s = {0, 0, 0, 0}, in, out;
  for (int x = 0; x < std::min(radius, w - 1) + 1; ++x) {
    value(x, in);
    s += in;
  }
  for (int x = 0; x < w; ++x) {
    for (int c = 0; c < 4; ++c) sums[4 * x + c] = static_cast<float>(s[c]);
    value(x + radius + 1, in);
    value(x - radius, out);
    s += in - out;  // one addition on the running chain
  }
}

typedef float Sums4 __attribute__((vector_size(16)));  // a row's window sums, as stored

// The column sums of the window rows brought up to date, row `entering` added and `leaving`
// taken away (either may be the zero row), in one pass; then, where `finished` is given (a
// row whose window the columns now hold), its texels get the bounce
//   e += albedo * (sum / count) * (1 - svf).
// perCount[c] is 1 / c for the counts a window can have (then no division per texel), empty
// when they are too many (a huge radius), then 1 / c is divided out.
TERRALUX_AVX2_CLONES
void updateColumnsAndFinish(double* column, const float* entering, const float* leaving, int w,
                            const std::uint8_t* voids, const float* svf, const Rgb& albedo,
                            std::span<const double> perCount, Rgb* finished) {
  const Sums a = {albedo.r, albedo.g, albedo.b, 0};
  for (int x = 0; x < w; ++x) {
    // (memcpy: the vectors' alignment differs between the copies; the memory is 16-aligned)
    Sums4 in, out;
    Sums c;
    std::memcpy(&in, entering + 4 * x, sizeof in);
    std::memcpy(&out, leaving + 4 * x, sizeof out);
    std::memcpy(&c, column + 4 * x, sizeof c);
    c = c + __builtin_convertvector(in, Sums) - __builtin_convertvector(out, Sums);
    std::memcpy(column + 4 * x, &c, sizeof c);
    if (!finished || voids[x]) continue;
    const double count = std::max(c[3], 1.0);
    const auto entry = static_cast<std::size_t>(count);
    const double k = entry < perCount.size() ? perCount[entry] : 1.0 / count;
    const Sums bounce = a * (c * k) * static_cast<double>(1.0f - svf[x]);
    for (int ch = 0; ch < 3; ++ch) finished[x][ch] += static_cast<float>(bounce[ch]);
  }
}

}  // namespace

void lightWithNeighbourhood(const LightingGeometry& g, int radius, const Rgb& albedo,
                            const DirectRow& direct, std::span<Rgb> e,
                            std::vector<float>& scratch, Executor& executor) {
  const int w = g.width, h = g.height;
  // A band recomputes the direct light of `radius` rows beyond each of its edges (another
  // band's rows, not written here): bands of at least 8 radius rows keep that under 25 %.
  const int conc = std::max(executor.concurrency(), 1);
  const int bandRows =
      conc == 1 ? h : std::max((h + 2 * conc - 1) / (2 * conc), std::min(8 * radius, h));
  const int bands = (h + bandRows - 1) / bandRows;
  // The window rows of the texel being finished and the row leaving them; never more rows
  // than the geometry has (then no two rows share a slot), so a huge radius costs no memory.
  const int ring = std::min(2 * radius + 2, h);
  const std::size_t slot = static_cast<std::size_t>(ring) * w * 4;
  scratch.resize(slot * bands);
  // 1 / count for every count a window of (2 radius + 1)^2 texels can have, when that is
  // not many: the same value as the division, without one per texel.
  const double window = std::min(static_cast<double>(2 * radius + 1) * (2 * radius + 1),
                                 static_cast<double>(g.texels()));
  std::vector<double> perCount(window <= 1 << 16 ? static_cast<std::size_t>(window) + 1 : 0);
  for (std::size_t c = 1; c < perCount.size(); ++c) perCount[c] = 1.0 / static_cast<double>(c);
  const std::vector<float> zeros(static_cast<std::size_t>(w) * 4, 0.0f);
  executor.parallelFor(static_cast<std::size_t>(bands), [&](std::size_t b0, std::size_t b1) {
    std::vector<double> column(static_cast<std::size_t>(w) * 4);
    std::vector<Rgb> outside(static_cast<std::size_t>(w));  // a row of another band
    for (std::size_t b = b0; b < b1; ++b) {
      float* sums = scratch.data() + slot * b;
      auto ringRow = [&](int q) { return sums + static_cast<std::size_t>(q % ring) * w * 4; };
      std::fill(column.begin(), column.end(), 0.0);
      const int y0 = static_cast<int>(b) * bandRows, y1 = std::min(h, y0 + bandRows);
      const int first = std::max(0, y0 - radius), last = std::min(h, y1 + radius);
      // Row q joins the window sums; row q - radius, whose window [q - 2 radius, q] is then
      // complete, is finished.
      for (int q = first; q < y1 + radius; ++q) {
        const float* entering = zeros.data();
        if (q < last) {
          Rgb* row = q >= y0 && q < y1 ? e.data() + static_cast<std::size_t>(q) * w : outside.data();
          direct(q, row);
          rowWindowSums(g, q, row, radius, ringRow(q));
          entering = ringRow(q);
        }
        const float* leaving = q - 2 * radius - 1 >= first ? ringRow(q - 2 * radius - 1) : zeros.data();
        const int r = q - radius;
        const std::size_t i = static_cast<std::size_t>(std::max(r, 0)) * w;
        updateColumnsAndFinish(column.data(), entering, leaving, w, g.voids.data() + i,
                               g.svf.data() + i, albedo, perCount,
                               r >= y0 ? e.data() + i : nullptr);
      }
    }
  });
}

}  // namespace terralux
