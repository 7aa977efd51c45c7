#pragma once
// Fast, reproducible random numbers for the noise model: xoshiro256** seeded by splitmix64, a counter-based
// splitmix64 for the pixels (each pixel's words a function of its index, so that four or eight pixels can be drawn
// at once and a seed gives the same frame on any CPU), a 128-layer ziggurat for the normal distribution (Marsaglia &
// Tsang 2000; exact, ~4 ns), Poisson by inversion (small mean) or transformed rejection (large mean, exact), and a
// one-normal Poisson approximation for large means (the frame's pixels). Internal to render.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

namespace starfix::render::detail {

inline std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Derives independent stream seeds from (seed, stream) pairs.
inline std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t x = seed ^ (0xd1b54a32d192ed03ULL * (stream + 1));
  splitmix64(x);
  return splitmix64(x);
}

// The n-th word of the counter-based stream `key`: splitmix64's output function at key + (n + 1) gamma, which is
// splitmix64's own sequence (it passes BigCrush) read at any position without its predecessors.
inline constexpr std::uint64_t kSplitmixGamma = 0x9e3779b97f4a7c15ULL;
inline std::uint64_t splitmix64_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
inline std::uint64_t counter_word(std::uint64_t key, std::uint64_t n) {
  return splitmix64_mix(key + (n + 1) * kSplitmixGamma);
}

// A uniform in [0, 1) from a word's top 52 bits, as a double in [1, 2) less one: exact, and the same four at a time
// in a vector register (no 64-bit integer conversion needed).
inline double uniform52(std::uint64_t word) {
  return std::bit_cast<double>((word >> 12) | 0x3ff0000000000000ULL) - 1.0;
}

class Xoshiro256 {
 public:
  using result_type = std::uint64_t;
  explicit Xoshiro256(std::uint64_t seed) {
    for (auto& s : s_) s = splitmix64(seed);
  }
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~0ULL; }
  result_type operator()() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  double uniform() { return static_cast<double>((*this)() >> 11) * 0x1.0p-53; }  // [0, 1)

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::array<std::uint64_t, 4> s_{};
};

class Ziggurat {
 public:
  Ziggurat() {
    constexpr double r = 3.442619855899;  // start of the tail for 128 layers
    constexpr double v = 9.91256303526217e-3;
    constexpr double m = 2147483648.0;
    double dn = r, tn = r;
    const double q = v / std::exp(-0.5 * dn * dn);
    k_[0] = static_cast<std::uint32_t>((dn / q) * m);
    k_[1] = 0;
    w_[0] = q / m;
    w_[127] = dn / m;
    f_[0] = 1.0;
    f_[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(v / dn + std::exp(-0.5 * dn * dn)));
      k_[i + 1] = static_cast<std::uint32_t>((dn / tn) * m);
      tn = dn;
      f_[i] = std::exp(-0.5 * dn * dn);
      w_[i] = dn / m;
    }
  }
  template <class Rng>
  double operator()(Rng& rng) const {
    return from(rng(), rng);
  }
  // The deviate whose first attempt is the word `bits`; a rejection continues from rng (~1.2 % of the draws).
  template <class Rng>
  double from(std::uint64_t bits, Rng& rng) const {
    for (;; bits = rng()) {
      const auto hz = static_cast<std::int32_t>(bits & 0xffffffffULL);
      const int iz = static_cast<int>((bits >> 32) & 127);
      const std::uint32_t abs_hz =
          hz < 0 ? static_cast<std::uint32_t>(-static_cast<std::int64_t>(hz)) : static_cast<std::uint32_t>(hz);
      if (abs_hz < k_[iz]) return hz * w_[iz];
      const double x = hz * w_[iz];
      if (iz == 0) {  // the tail beyond r
        constexpr double r = 3.442619855899;
        double xt = 0.0, y = 0.0;
        do {
          xt = -std::log(uniform_open(rng)) / r;
          y = -std::log(uniform_open(rng));
        } while (y + y < xt * xt);
        return hz > 0 ? r + xt : -r - xt;
      }
      if (f_[iz] + uniform_open(rng) * (f_[iz - 1] - f_[iz]) < std::exp(-0.5 * x * x)) return x;
    }
  }
  // The layers' acceptance bounds and widths, for the vector code's first attempt (|hz| < k[iz]: hz w[iz]).
  const std::uint32_t* k_table() const { return k_.data(); }
  const double* w_table() const { return w_.data(); }

 private:
  template <class Rng>
  static double uniform_open(Rng& rng) {
    return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
  }
  std::array<std::uint32_t, 128> k_{};
  std::array<double, 128> w_{}, f_{};
};

// Inversion of Poisson(mean) at the uniform u, from P(0) = p0 = e^-mean.
inline int poisson_inversion(double mean, double u, double p0) {
  double p = p0, cdf = p;
  int k = 0;
  while (u >= cdf && k < 1000) {
    ++k;
    p *= mean / k;
    cdf += p;
  }
  return k;
}

// e^-x for 0 <= x < 1 (the fraction above a dim pixel's table) in a fixed order of IEEE operations, so that the
// vector code gets the same bits (libm's exp is not that): e^-(i/64) from a table times the Taylor series of e^-b,
// b = x - i/64 < 1/64, to b^6 (truncation < 5e-17). The table is the series to x^17 at i/64, evaluated at compile
// time (each operation rounded as at run time). A short chain: the vector loop waits on it.
inline constexpr int kExpSteps = 64;
constexpr double inverse_factorial(int n) {
  double f = 1.0;
  for (int k = 2; k <= n; ++k) f *= k;
  return 1.0 / f;
}
constexpr double exp_neg_taylor(double x, int degree) {
  double p = inverse_factorial(degree);
  for (int n = degree - 1; n >= 0; --n) p = p * -x + inverse_factorial(n);
  return p;
}
inline constexpr std::array<double, kExpSteps + 1> kExpNegStep = [] {
  std::array<double, kExpSteps + 1> t{};
  for (int i = 0; i <= kExpSteps; ++i) t[static_cast<std::size_t>(i)] = exp_neg_taylor(i / double{kExpSteps}, 17);
  return t;
}();
inline constexpr std::array<double, 7> kExpNegSeries = [] {
  std::array<double, 7> c{};
  for (int n = 0; n < 7; ++n) c[static_cast<std::size_t>(n)] = inverse_factorial(n);
  return c;
}();
inline double exp_neg_unit(double x) {
  const int i = static_cast<int>(x * kExpSteps);  // x * 64 and i / 64 are exact, and so is b (Sterbenz)
  const double b = x - i * (1.0 / kExpSteps);
  const double t = -b;
  double p = kExpNegSeries[6];
  for (int n = 5; n >= 0; --n) p = p * t + kExpNegSeries[static_cast<std::size_t>(n)];
  return kExpNegStep[static_cast<std::size_t>(i)] * p;
}

// Poisson(mean) for a varying mean: inversion for small means; above 30 Hormann's transformed rejection with
// squeeze (PTRS, "The transformed rejection method for generating Poisson random variables", 1993), exact and
// without the per-call set-up of std::poisson_distribution (which dominated frames with the Earth's disk in view).
template <class Rng>
int poisson(Rng& rng, double mean) {
  if (mean <= 0.0) return 0;
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  if (mean < 30.0) {
    const double u = uniform();
    // P(0) = e^-mean >= 1 - mean: below that (less a few rounding steps) the answer is 0 without the exponential,
    // exactly as the inversion would give it.
    if (u < 1.0 - mean - 0x1p-50) return 0;
    return poisson_inversion(mean, u, std::exp(-mean));
  }
  const double slam = std::sqrt(mean);
  const double b = 0.931 + 2.53 * slam, a = -0.059 + 0.02483 * b;
  const double inv_alpha = 1.1239 + 1.1328 / (b - 3.4), vr = 0.9277 - 3.6224 / (b - 2.0);
  for (;;) {
    const double U = uniform() - 0.5, V = uniform(), us = 0.5 - std::abs(U);
    const double k = std::floor((2.0 * a / us + b) * U + mean + 0.43);
    if (us >= 0.07 && V <= vr) return static_cast<int>(k);
    if (k < 0.0 || (us < 0.013 && V > us)) continue;
    // The exact test, for the ~10 % of draws outside the squeeze: log(mean) is needed here only.
    if (std::log(V) + std::log(inv_alpha) - std::log(a / (us * us) + b) <=
        -mean + k * std::log(mean) - std::lgamma(k + 1.0))
      return static_cast<int>(k);
  }
}

// Poisson(mean) for a pixel: exact (inversion) below 30; above, from one normal deviate by the Cornish-Fisher
// expansion to the skewness term, k = floor(mean + s z + (z^2 - 1) / 6 + 1/2) with s = sqrt(mean - 5/36): the
// mean and variance of k are the Poisson's (the 5/36 takes out what the skew term and the rounding add), its
// skewness 1/sqrt(mean) to O(1/mean), and its distribution function differs from the Poisson's by at most 3e-4 at
// a mean of 30 and 3e-5 at 300 (invisible in a million draws; tests/render/random_test.cpp). One ziggurat draw
// instead of a rejection loop with a square root: the pixels of the Earth's disk (300 e-) cost a third.
constexpr double kOneNormalPoissonMin = 30.0;  // the mean from which poisson_pixel draws one normal
// The one-normal deviate of a mean >= kOneNormalPoissonMin from its normal z.
inline int one_normal_poisson(double mean, double z) {
  const double k = mean + std::sqrt(mean - 5.0 / 36.0) * z + (z * z - 1.0) / 6.0 + 0.5;
  return k > 0.0 ? static_cast<int>(k) : 0;
}
// Poisson(mean) + N(0, read_var) electrons, a lit pixel's charge and read noise, from one normal deviate z of the
// sum: the Cornish-Fisher expansion to its skewness term, x = mean + s z + c (z^2 - 1), c = mean / (6 S^2),
// s = sqrt(S^2 - 2 c^2), S^2 = mean + read_var: the sum's mean and variance exact, its third cumulant to O(c^3). Its
// distribution function differs from the sum's by at most 6.5e-5 at a mean of 30 with 5 e- read noise, 1.0e-5 at
// 100, 1.1e-6 at 6750 (half a full well), 2.3e-4 at 30 with 1 e-: less than drawing one_normal_poisson and then the
// read noise does (8.6e-5, 5.3e-5, 1.1e-6, 2.8e-4), with one normal instead of two. Continuous: under a read noise
// of an electron or more the charge's integer steps do not show (their ripple is e^-2 pi^2 read_var).
inline double one_normal_sum(double mean, double read_var, double z) {
  const double S2 = mean + read_var, c = mean / (6.0 * S2), s = std::sqrt(S2 - 2.0 * c * c);
  return mean + s * z + c * (z * z - 1.0);
}
template <class Rng>
int poisson_pixel(Rng& rng, const Ziggurat& normal, double mean) {
  if (mean < kOneNormalPoissonMin) return poisson(rng, mean);
  return one_normal_poisson(mean, normal(rng));
}

}  // namespace starfix::render::detail
