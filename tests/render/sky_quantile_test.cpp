// The sky's joint table (render/src/sky_quantile.hpp, internal to render): the deviate x = K k + r z of a dark pixel,
// k ~ Poisson(dark), z ~ N(0, 1), from one word by the tabulated inverse of its distribution function.
#include "sky_quantile.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>

#include "random.hpp"

namespace starfix::render::detail {
namespace {

// The distribution functions written out here, apart from the table's: Poisson terms from lgamma, the normal's
// tails from erfc.
double lower_tail(double dark, double K, double r, double x) {
  double sum = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double p = dark > 0.0 ? std::exp(-dark + k * std::log(dark) - std::lgamma(k + 1.0)) : (k == 0 ? 1.0 : 0.0);
    sum += p * 0.5 * std::erfc(-(x - K * k) / (r * std::sqrt(2.0)));
  }
  return sum;
}
double upper_tail(double dark, double K, double r, double x) {
  double sum = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double p = dark > 0.0 ? std::exp(-dark + k * std::log(dark) - std::lgamma(k + 1.0)) : (k == 0 ? 1.0 : 0.0);
    sum += p * 0.5 * std::erfc((x - K * k) / (r * std::sqrt(2.0)));
  }
  return sum;
}

// The word's w in [0, 1/2) and half, as sky_quantile reads them.
double w_of(std::uint64_t word) {
  return std::bit_cast<double>((word >> 12) | 0x3fe0000000000000ULL) - 0.5;
}

struct Sensor {
  double dark_e, K, read_dn;
};
// The default sensor (12.5 e- dark, 0.3 DN/e-, 5 e- read noise), the low-noise one (0.1 e-, 1 e-), none dark.
constexpr Sensor kSensors[] = {{12.5, 0.3, 1.5}, {0.1, 0.3, 0.3}, {0.0, 0.3, 1.5}, {29.0, 1.0, 13.0}};

// At words drawn at random, into both tails down to the table's end (2^-41): the distribution function at the
// deviate is the word's w on its half to 2e-8 of w (the midpoint check's bound is kTolerance, 1e-7; the cubics reach
// ~1.4e-8). A cubic with its slope wrong at one end (a factor 2 at the octaves' joins) fails by ~1e-2.
TEST(SkyQuantile, TheDeviateInvertsTheDistributionFunctionIntoBothTails) {
  for (const Sensor& s : kSensors) {
    const auto table = SkyQuantile::shared(s.dark_e, s.K, s.read_dn);
    ASSERT_TRUE(table) << "dark " << s.dark_e;
    EXPECT_LT(table->max_error(), 2e-8);
    double worst = 0.0;
    for (std::uint64_t i = 0; i < 20000; ++i) {
      // Every fourth word's w pushed deep into its tail: the words' top bits cleared by 0..40 places.
      std::uint64_t word = counter_word(77, i);
      if (i % 4 == 0) word = ((word >> 12 >> (i / 4 % 41)) << 12) | (word & 0xfff);
      const double w = w_of(word);
      if (w < std::ldexp(1.0, -41)) continue;
      const double x = (*table)(word);
      const double g = word & 1 ? upper_tail(s.dark_e, s.K, s.read_dn, x) : lower_tail(s.dark_e, s.K, s.read_dn, x);
      worst = std::max(worst, std::abs(g - w) / w);
    }
    EXPECT_LT(worst, 2e-8) << "dark " << s.dark_e;
  }
}

// Beyond w = 2^-41 on either side the deviate stays at that quantile.
TEST(SkyQuantile, TheFarTailsStopAtTheTablesEnd) {
  const auto table = SkyQuantile::shared(12.5, 0.3, 1.5);
  ASSERT_TRUE(table);
  const double low = (*table)(0), high = (*table)(1);  // w = 0 on each half
  EXPECT_NEAR(lower_tail(12.5, 0.3, 1.5, low), std::ldexp(1.0, -41), 1e-7 * std::ldexp(1.0, -41));
  EXPECT_NEAR(upper_tail(12.5, 0.3, 1.5, high), std::ldexp(1.0, -41), 1e-7 * std::ldexp(1.0, -41));
  EXPECT_EQ((*table)(std::uint64_t{1} << 20), low);  // w = 2^-45
  // A normal's 2^-41 quantile is 7.0 sigma out; the dark charge's skew moves both ends up (sigma 1.84 DN, mean
  // 3.75 DN): nothing is drawn beyond 8 sigma.
  EXPECT_GT((low - 3.75) / std::sqrt(3.375), -7.0);
  EXPECT_LT((high - 3.75) / std::sqrt(3.375), 8.0);
  EXPECT_GT((high - 3.75) / std::sqrt(3.375), 7.0);
}

// Four million deviates: mean K dark, variance K^2 dark + r^2 and third central moment K^3 dark (the normal adds
// none), each within 4 standard errors.
TEST(SkyQuantile, MomentsAreTheConvolutions) {
  for (const Sensor& s : kSensors) {
    const auto table = SkyQuantile::shared(s.dark_e, s.K, s.read_dn);
    ASSERT_TRUE(table);
    const double mean = s.K * s.dark_e, var = s.K * s.K * s.dark_e + s.read_dn * s.read_dn;
    const double third = s.K * s.K * s.K * s.dark_e;
    const int n = 4000000;
    double s1 = 0.0, s2 = 0.0, s3 = 0.0;
    for (int i = 0; i < n; ++i) {
      const double d = (*table)(counter_word(5, static_cast<std::uint64_t>(i))) - mean;
      s1 += d, s2 += d * d, s3 += d * d * d;
    }
    EXPECT_NEAR(s1 / n, 0.0, 4.0 * std::sqrt(var / n)) << "dark " << s.dark_e;
    EXPECT_NEAR(s2 / n, var, 4.0 * var * std::sqrt(2.0 / n)) << "dark " << s.dark_e;
    EXPECT_NEAR(s3 / n, third, 4.0 * std::sqrt(15.0 * var * var * var / n)) << "dark " << s.dark_e;
  }
}

// A read noise far below the gain makes the distribution a comb of narrow peaks, which cubics between quantiles do
// not follow: no table (the pixels then draw k and z apart), and none for a mean in the one-normal range.
TEST(SkyQuantile, NoTableWhereTheCubicsCannotFollow) {
  EXPECT_FALSE(SkyQuantile::shared(12.5, 0.3, 0.05));
  EXPECT_GT(SkyQuantile(12.5, 0.3, 0.05).max_error(), SkyQuantile::kTolerance);
  EXPECT_FALSE(SkyQuantile::shared(40.0, 0.3, 1.5));
  EXPECT_FALSE(SkyQuantile::shared(12.5, 0.3, 0.0));
}

}  // namespace
}  // namespace starfix::render::detail
