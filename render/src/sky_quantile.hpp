#pragma once
// A sky pixel's dark charge and read noise as one deviate: x = K k + r z (DN), k ~ Poisson(dark), z ~ N(0, 1), drawn
// by the inverse of its distribution function from one word. Two exact draws (a table for k, a ziggurat for z) cost
// a sky pixel two hashed words and three table reads; this costs one word and one read, with no rejections.
//
// The inverse is tabulated in cells that are narrow relative to their distance from either end (the tails are
// log-like there): bit 0 of the word picks the lower or upper half, its top 52 bits give w in [0, 1/2), the lower
// half's x = F^-1(w), the upper half's S^-1(w) = F^-1(1 - w). w's binary exponent picks one of 40 octaves
// [2^-(o+2), 2^-(o+1)) and its next 5 bits one of 32 cells there (each 1/32 of its octave wide); the remaining 47
// bits are the position t in [0, 1) across the cell, where x is a cubic (Hermite: x and dx/dt exact at both ends).
// Below w = 2^-41 (probability 2^-41 for each tail, ~1e-6 pixels a frame) x stays at that quantile: nothing
// further out than ~7-8 sigma is drawn. Internal to render.
#include <bit>
#include <cstdint>
#include <memory>
#include <vector>

namespace starfix::render::detail {

inline constexpr int kSkyOctaves = 40, kSkyCellBits = 5, kSkyCellsPerOctave = 1 << kSkyCellBits;
inline constexpr std::uint64_t kSkyCellsPerHalf = kSkyOctaves * kSkyCellsPerOctave;

// x for a word, from the cells (4 doubles each: x = c0 + t (c1 + t (c2 + t c3)); the lower half's first).
inline double sky_quantile(const double* cells, std::uint64_t word) {
  const double w = std::bit_cast<double>((word >> 12) | 0x3fe0000000000000ULL) - 0.5;  // exact
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(w);
  const std::uint64_t octave = 1021 - (bits >> 52);  // w < 1/2: the exponent field is at most 1021
  std::uint64_t cell = kSkyCellsPerHalf - kSkyCellsPerOctave;
  double t = 0.0;
  if (octave < kSkyOctaves) {
    cell = octave * kSkyCellsPerOctave + ((bits >> (52 - kSkyCellBits)) & (kSkyCellsPerOctave - 1));
    t = std::bit_cast<double>(((bits << kSkyCellBits) & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL) - 1.0;
  }
  const double* c = cells + 4 * (cell + (word & 1) * kSkyCellsPerHalf);
  return c[0] + t * (c[1] + t * (c[2] + t * c[3]));
}

class SkyQuantile {
 public:
  // The table for a dark mean (e-), an ADC gain K (DN/e-) and a read noise r (DN), shared by every caller with the
  // same three in this process (building it traces ~2600 quantiles, 17 ms). Null where the cubics cannot be verified to
  // kTolerance (a read noise much below the gain, whose distribution is a comb; a mean so large that the one-normal
  // Poisson takes over): the pixel loop then draws k and z apart, as without a table.
  static std::shared_ptr<const SkyQuantile> shared(double dark_mean_e, double gain_dn_per_e, double read_dn);

  // The verification: at every cell's midpoint the distribution function of the cubic's x is its w to within this
  // fraction of w (the tail probability on that side).
  static constexpr double kTolerance = 1e-7;

  SkyQuantile(double dark_mean_e, double gain_dn_per_e, double read_dn);
  bool verified() const { return max_error_ <= kTolerance; }
  double max_error() const { return max_error_; }                  // the largest relative error at the midpoints
  const double* cells() const { return cells_.data() + offset_; }  // 32-byte aligned
  double operator()(std::uint64_t word) const { return sky_quantile(cells(), word); }

 private:
  double tail(double x, bool upper) const;  // the exact P(x' <= x), or P(x' > x) for the upper half
  double density(double x) const;
  double quantile(double w, bool upper, double start) const;
  double gain_, read_, sigma_;  // sigma_: the deviate's standard deviation
  std::vector<double> pmf_;     // Poisson(dark) for k = 0 .. while it matters
  std::vector<double> cells_;
  std::size_t offset_ = 0;
  double max_error_ = 0.0;
};

}  // namespace starfix::render::detail
