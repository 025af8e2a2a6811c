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

// Window sums along row y of its direct light `row`: r, g, b and the count of valid texels
// over columns [x - radius, x + radius] clipped to the row (running sums in double), in four
// planes of w floats (sums[c * w + x]), so that the columns are summed across texels.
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
    for (int c = 0; c < 4; ++c) sums[c * w + x] = static_cast<float>(s[c]);
    value(x + radius + 1, in);
    value(x - radius, out);
    s += in - out;  // one addition on the running chain
  }
}

typedef double Doubles8 __attribute__((vector_size(64)));
typedef float Floats8 __attribute__((vector_size(32)));

// The column sums (four planes of w doubles: r, g, b, count) brought up to date, row
// `entering` added and `leaving` taken away (either may be the zero row); then, where
// `finished` is given (a row whose window the columns now hold), its texels get the bounce
//   e += albedo * (sum / count) * (1 - svf),
// eight texels at a time in the lanes (the same operations in the same order as one at a
// time: no multiply-add to fuse, so every copy gives the same bits).
TERRALUX_AVX512_CLONES
void updateColumnsAndFinish(double* column, const float* entering, const float* leaving, int w,
                            const std::uint8_t* voids, const float* svf, const Rgb& albedo,
                            Rgb* finished) {
  // (memcpy: a vector type's alignment differs between the copies)
  auto loadD = [](const double* p, Doubles8& v) { std::memcpy(&v, p, sizeof v); };
  auto loadF = [](const float* p, Floats8& v) { std::memcpy(&v, p, sizeof v); };
  const int wide = w / 8 * 8;
  for (int c = 0; c < 4; ++c) {
    double* col = column + static_cast<std::size_t>(c) * w;
    const float* in = entering + static_cast<std::size_t>(c) * w;
    const float* out = leaving + static_cast<std::size_t>(c) * w;
    for (int x = 0; x < wide; x += 8) {
      Doubles8 s;
      Floats8 a, b;
      loadD(col + x, s);
      loadF(in + x, a);
      loadF(out + x, b);
      s = s + __builtin_convertvector(a, Doubles8) - __builtin_convertvector(b, Doubles8);
      std::memcpy(col + x, &s, sizeof s);
    }
    for (int x = wide; x < w; ++x)
      col[x] = col[x] + static_cast<double>(in[x]) - static_cast<double>(out[x]);
  }
  if (!finished) return;
  const std::size_t plane = static_cast<std::size_t>(w);
  const double* sum[4] = {column, column + plane, column + 2 * plane, column + 3 * plane};
  const Doubles8 one = {1, 1, 1, 1, 1, 1, 1, 1};
  const Floats8 onef = {1, 1, 1, 1, 1, 1, 1, 1};
  for (int x = 0; x < wide; x += 8) {
    Doubles8 n;
    Floats8 sv;
    loadD(sum[3] + x, n);
    loadF(svf + x, sv);
    const Doubles8 k = one / (n < one ? one : n);  // 1 / std::max(count, 1)
    const Doubles8 seen = __builtin_convertvector(onef - sv, Doubles8);
    Floats8 bounce[3];
    for (int c = 0; c < 3; ++c) {
      Doubles8 s;
      loadD(sum[c] + x, s);
      bounce[c] = __builtin_convertvector(static_cast<double>(albedo[c]) * (s * k) * seen, Floats8);
    }
    for (int l = 0; l < 8; ++l)
      if (!voids[x + l])
        for (int c = 0; c < 3; ++c) finished[x + l][c] += bounce[c][l];
  }
  for (int x = wide; x < w; ++x) {
    if (voids[x]) continue;
    const double k = 1.0 / std::max(sum[3][x], 1.0);
    const double seen = static_cast<double>(1.0f - svf[x]);
    for (int c = 0; c < 3; ++c)
      finished[x][c] += static_cast<float>(static_cast<double>(albedo[c]) * (sum[c][x] * k) * seen);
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
                               g.svf.data() + i, albedo,
                               r >= y0 ? e.data() + i : nullptr);
      }
    }
  });
}

}  // namespace terralux
