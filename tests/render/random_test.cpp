// The noise model's random numbers (render/src/random.hpp, internal to render): the pixel Poisson sampler against
// the Poisson distribution it stands for, exact below a mean of 30 and a one-normal approximation above.
#include "random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace starfix::render::detail {
namespace {

// Each term in logs: exp(-mean) alone underflows for large means.
double poisson_pmf(double mean, int k) {
  return std::exp(-mean + k * std::log(mean) - std::lgamma(k + 1.0));
}

struct Moments {
  double mean = 0, var = 0, skew = 0, ks = 0;  // ks: largest distance of the sample's CDF from the Poisson's
};

Moments sample(double mean, int n, std::uint64_t seed) {
  Xoshiro256 rng(seed);
  const Ziggurat normal;
  std::vector<int> counts(static_cast<std::size_t>(mean + 20.0 * std::sqrt(mean) + 20.0), 0);
  double s1 = 0, s2 = 0, s3 = 0;
  for (int i = 0; i < n; ++i) {
    const int k = poisson_pixel(rng, normal, mean);
    ++counts.at(static_cast<std::size_t>(k));
    const double d = k - mean;
    s1 += d, s2 += d * d, s3 += d * d * d;
  }
  Moments m;
  m.mean = mean + s1 / n;
  m.var = s2 / n - (s1 / n) * (s1 / n);
  m.skew = (s3 / n) / std::pow(m.var, 1.5);
  double cum = 0, cdf = 0;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    cum += counts[k];
    cdf += poisson_pmf(mean, static_cast<int>(k));
    m.ks = std::max(m.ks, std::abs(cum / n - cdf));
  }
  return m;
}

TEST(PoissonPixel, MeanVarianceSkewnessAndDistributionAreThePoissons) {
  // 2 million draws: standard errors of the mean sqrt(mean/n), of the variance mean sqrt(2/n), of the skewness
  // sqrt(6/n); the sample CDF's largest distance from the true one stays below 1.63/sqrt(n) (KS at 1 %). A normal
  // approximation without the skew term misses the CDF by ~1e-2 at 30, without the 5/36 the variance by 0.46 %:
  // each would fail here.
  const int n = 2'000'000;
  for (const double mean : {3.0, 29.0, 30.0, 80.0, 312.5, 5000.0}) {
    const Moments m = sample(mean, n, 7);
    EXPECT_NEAR(m.mean, mean, 4.0 * std::sqrt(mean / n)) << mean;
    EXPECT_NEAR(m.var / mean, 1.0, 4.0 * std::sqrt(2.0 / n)) << mean;
    EXPECT_NEAR(m.skew * std::sqrt(mean), 1.0, 4.0 * std::sqrt(6.0 / n) * std::sqrt(mean)) << mean;
    EXPECT_LT(m.ks, 1.63 / std::sqrt(n)) << mean;
  }
}

// Below a mean of 1 (a dim pixel's fraction above its table) most draws end before the exponential: the first
// step's squeeze e^-mean >= 1 - mean. The distribution is the Poisson's all the same: P(0) and P(1) within 4 standard
// errors, the mean, the variance (its standard error sqrt(mean (1 + 2 mean) / n)) and the whole CDF.
TEST(PoissonPixel, SmallMeansAreThePoissons) {
  const int n = 2'000'000;
  for (const double mean : {1e-6, 0.05, 0.4, 0.9, 0.999}) {
    Xoshiro256 rng(17);
    std::vector<int> counts(40, 0);
    double s1 = 0, s2 = 0;
    for (int i = 0; i < n; ++i) {
      const int k = poisson(rng, mean);
      ++counts.at(static_cast<std::size_t>(k));
      s1 += k, s2 += static_cast<double>(k) * k;
    }
    const double m = s1 / n, v = s2 / n - m * m;
    EXPECT_NEAR(m, mean, 4.0 * std::sqrt(mean / n)) << mean;
    EXPECT_NEAR(v, mean, 4.0 * std::sqrt(mean * (1.0 + 2.0 * mean) / n)) << mean;
    for (int k = 0; k < 2; ++k) {
      const double p = poisson_pmf(mean, k);
      EXPECT_NEAR(counts[static_cast<std::size_t>(k)] / double(n), p, 4.0 * std::sqrt(p * (1.0 - p) / n) + 1e-9)
          << mean << " k " << k;
    }
    double cum = 0, cdf = 0, ks = 0;
    for (std::size_t k = 0; k < counts.size(); ++k) {
      cum += counts[k];
      cdf += poisson_pmf(mean, static_cast<int>(k));
      ks = std::max(ks, std::abs(cum / n - cdf));
    }
    EXPECT_LT(ks, 1.63 / std::sqrt(n)) << mean;
  }
}

TEST(PoissonPixel, NeverNegativeAndReproducible) {
  Xoshiro256 a(3), b(3);
  const Ziggurat normal;
  for (int i = 0; i < 100000; ++i) {
    const int ka = poisson_pixel(a, normal, 30.0);
    ASSERT_GE(ka, 0);
    ASSERT_EQ(ka, poisson_pixel(b, normal, 30.0));
  }
}

}  // namespace
}  // namespace starfix::render::detail
