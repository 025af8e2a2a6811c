// lightWithNeighbourhood (interreflection.h): direct light and the neighbourhood bounce in one
// pass over the rows, so that the lightmap is written once and the window sums are made from
// rows still in cache (the two-pass addInterreflection streams 16 bytes per texel of row sums
// through memory twice).
#include <algorithm>
#include <array>
#include <cmath>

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

// Adds sign times the window sums of a row to the column sums.
TERRALUX_AVX2_CLONES
void addToColumns(std::span<double> column, const float* row, double sign) {
  for (std::size_t j = 0; j < column.size(); ++j) column[j] += sign * row[j];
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
  executor.parallelFor(static_cast<std::size_t>(bands), [&](std::size_t b0, std::size_t b1) {
    std::vector<double> column(static_cast<std::size_t>(w) * 4);
    std::vector<Rgb> outside(static_cast<std::size_t>(w));  // a row of another band
    for (std::size_t b = b0; b < b1; ++b) {
      float* sums = scratch.data() + slot * b;
      auto ringRow = [&](int q) { return sums + static_cast<std::size_t>(q % ring) * w * 4; };
      auto addRow = [&](int q, double sign) { addToColumns(column, ringRow(q), sign); };
      std::fill(column.begin(), column.end(), 0.0);
      const int y0 = static_cast<int>(b) * bandRows, y1 = std::min(h, y0 + bandRows);
      const int first = std::max(0, y0 - radius), last = std::min(h, y1 + radius);
      // Row q joins the window sums; row q - radius, whose window [q - 2 radius, q] is then
      // complete, is finished.
      for (int q = first; q < y1 + radius; ++q) {
        if (q < last) {
          Rgb* row = q >= y0 && q < y1 ? e.data() + static_cast<std::size_t>(q) * w : outside.data();
          direct(q, row);
          rowWindowSums(g, q, row, radius, ringRow(q));
          addRow(q, 1);
        }
        if (q - 2 * radius - 1 >= first) addRow(q - 2 * radius - 1, -1);
        const int r = q - radius;
        if (r < y0) continue;
        for (int x = 0; x < w; ++x) {
          const std::size_t i = static_cast<std::size_t>(r) * w + x;
          if (g.voids[i]) continue;
          const float seen = 1.0f - g.svf[i];
          const double* s = column.data() + 4 * x;
          const double perCount = 1.0 / std::max(s[3], 1.0);  // one division, not three
          for (int c = 0; c < 3; ++c)
            e[i][c] += static_cast<float>(albedo[c] * (s[c] * perCount) * seen);
        }
      }
    }
  });
}

}  // namespace terralux
