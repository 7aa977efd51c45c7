#include "starfix/render/noise.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace starfix::render {
namespace {

ElectronImage flat(const SensorConfig& c, double e) {
  return {c.camera.width_px, c.camera.height_px,
          std::vector<float>(static_cast<std::size_t>(c.camera.width_px) * c.camera.height_px, static_cast<float>(e))};
}

struct Stats {
  double mean = 0.0, var = 0.0;
  std::size_t n = 0;
};

// Mean of A and temporal variance from the difference of two frames (fixed patterns cancel): var(A - B) / 2.
Stats photon_transfer(const SensorNoise& noise, const ElectronImage& signal, const NoiseOptions& o = {}) {
  const DigitalImage a = noise.apply(signal, 101, o), b = noise.apply(signal, 202, o);
  std::vector<std::uint8_t> hot(a.dn.size(), 0);
  for (const auto& h : noise.hot_pixels()) hot[h.index] = 1;
  Stats s;
  double sum = 0, sum_d = 0, sum_d2 = 0;
  for (std::size_t k = 0; k < a.dn.size(); ++k) {
    if (hot[k]) continue;
    sum += a.dn[k];
    const double d = static_cast<double>(a.dn[k]) - b.dn[k];
    sum_d += d;
    sum_d2 += d * d;
    ++s.n;
  }
  s.mean = sum / s.n;
  s.var = (sum_d2 / s.n - (sum_d / s.n) * (sum_d / s.n)) / 2.0;
  return s;
}

// Every effect off: the expected signal alone, clipped at zero and the full well, converted by the gain and offset
// and rounded half up to the ADC's range (the saturated pixels counted).
TEST(SensorNoise, AnIdealDetectorQuantisesTheSignalAlone) {
  const SensorConfig c;
  const SensorNoise noise(c);
  ElectronImage signal = flat(c, 0.0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> e(-100.0, 1.2 * c.detector.full_well_e);
  for (float& v : signal.e) v = static_cast<float>(e(rng));
  NoiseOptions o;
  o.shot_noise = o.dark = o.fixed_patterns = o.read_noise = o.cosmic_rays = false;
  NoiseReport report;
  const DigitalImage d = noise.apply(signal, 1, o, &report);
  const double K = c.detector.adc_gain_dn_per_e, top = std::ldexp(1.0, c.detector.adc_bits) - 1.0;
  int saturated = 0;
  for (std::size_t k = 0; k < d.dn.size(); ++k) {
    const double clipped = std::clamp(static_cast<double>(signal.e[k]), 0.0, c.detector.full_well_e);
    const double expected = std::clamp(std::floor(K * clipped + c.detector.adc_offset_dn + 0.5), 0.0, top);
    ASSERT_EQ(d.dn[k], expected) << "pixel " << k << " signal " << signal.e[k];
    saturated += expected >= top;
  }
  EXPECT_EQ(report.saturated_pixels, saturated);
  EXPECT_GT(saturated, 0);
}

TEST(SensorNoise, PhotonTransferMatchesTheLinearModel) {
  const SensorConfig c;
  const SensorNoise noise(c);
  const double K = c.detector.adc_gain_dn_per_e;
  const double dark = noise.dark_mean_e();
  double mean_dsnu = 0.0, mean_gain = 0.0;
  std::size_t n = 0;
  std::vector<std::uint8_t> hot(noise.prnu_gain().size(), 0);
  for (const auto& h : noise.hot_pixels()) hot[h.index] = 1;
  for (std::size_t k = 0; k < hot.size(); ++k) {
    if (hot[k]) continue;
    mean_dsnu += noise.dsnu_e()[k];
    mean_gain += noise.prnu_gain()[k];
    ++n;
  }
  mean_dsnu /= n;
  mean_gain /= n;
  std::vector<double> means, vars;
  for (double mu : {0.0, 200.0, 1000.0, 4000.0, 9000.0}) {
    const Stats s = photon_transfer(noise, flat(c, mu));
    const double expected_mean = K * (mu * mean_gain + dark + mean_dsnu) + c.detector.adc_offset_dn;
    // Temporal variance: shot noise of signal and dark, read noise, and quantisation (1/12 DN^2).
    const double expected_var =
        K * K * (mu * mean_gain + dark) + K * K * c.detector.read_noise_e * c.detector.read_noise_e + 1.0 / 12.0;
    // Sampling errors: mean ~ sqrt(var/n) (~0.005 DN); variance ~ var * sqrt(2/n) (0.14 %).
    EXPECT_NEAR(s.mean, expected_mean, 0.02 + 5.0 * std::sqrt(expected_var / s.n)) << mu;
    EXPECT_NEAR(s.var / expected_var, 1.0, 6.0 * std::sqrt(2.0 / s.n)) << mu;
    means.push_back(s.mean);
    vars.push_back(s.var);
  }
  // The photon-transfer slope d(var)/d(mean) is the gain K.
  const double slope = (vars.back() - vars[1]) / (means.back() - means[1]);
  EXPECT_NEAR(slope, K, 0.01 * K);
}

// A dim lit pixel (limb glow, a star's wings) holds Poisson(dark + signal) electrons, whatever path draws it: the
// tabulated dark + j and inversion of the rest below a total of 30, one normal above. One electron per DN, no read
// noise or fixed patterns: the codes minus the offset are the electrons; their distribution function against the
// Poisson's (Kolmogorov distance, 1 % level 1.63 / sqrt(n) over the ~1M pixels).
TEST(SensorNoise, DimLitPixelsArePoissonOfDarkPlusSignal) {
  SensorConfig c;
  c.detector.adc_gain_dn_per_e = 1.0;
  const SensorNoise noise(c);
  NoiseOptions o;
  o.fixed_patterns = o.read_noise = o.cosmic_rays = false;
  const double dark = noise.dark_mean_e();
  ASSERT_GT(dark, 5.0);
  for (double signal : {0.37, 3.5, 9.99, 29.9 - dark, 31.0 - dark}) {
    const DigitalImage img = noise.apply(flat(c, signal), 7, o);
    const double mean = dark + static_cast<float>(signal);
    std::vector<double> hist;
    for (const std::uint16_t code : img.dn) {
      const auto k = static_cast<std::size_t>(code - c.detector.adc_offset_dn);
      if (k >= hist.size()) hist.resize(k + 1, 0.0);
      hist[k] += 1.0;
    }
    const double n = static_cast<double>(img.dn.size());
    double empirical = 0.0, cdf = 0.0, pmf = std::exp(-mean), distance = 0.0, sum = 0.0, sum2 = 0.0;
    for (std::size_t k = 0; k < hist.size() + 20; ++k) {
      if (k > 0) pmf *= mean / static_cast<double>(k);
      cdf += pmf;
      const double count = k < hist.size() ? hist[k] : 0.0;
      empirical += count / n;
      sum += count * k;
      sum2 += count * k * k;
      distance = std::max(distance, std::abs(empirical - cdf));
    }
    EXPECT_LT(distance, 1.63 / std::sqrt(n)) << "signal " << signal;
    EXPECT_NEAR(sum / n, mean, 4.0 * std::sqrt(mean / n)) << "signal " << signal;
    EXPECT_NEAR((sum2 / n - (sum / n) * (sum / n)) / mean, 1.0, 4.0 * std::sqrt(2.0 / n)) << "signal " << signal;
  }
}

// Each way a pixel's charge and read noise are drawn, against their exact convolution: a dark pixel and one of the
// glow's faint band (signal below 1 e-) as one deviate of the sky's table (render/src/sky_quantile.hpp), a dim one
// (mean below 30 e-) by a table and the ziggurat, a bright one as one normal of the sum (random.hpp's
// one_normal_sum: the Earth's disk, a flat field at half the well). Every effect on but the fixed patterns' spread
// (no DSNU, PRNU or hot pixels): a code n has the probability sum_k Poisson(k; dark + s) [Phi((n + 1/2 - o - K k) / r)
// - Phi((n - 1/2 - o - K k) / r)], o the offset. Four frames' codes against it: the Kolmogorov distance below its 1 %
// level, and the counts beyond 4 sigma on each side within 4 of their Poisson errors.
TEST(SensorNoise, ChargeAndReadNoiseReachTheCodeAsTheirConvolution) {
  SensorConfig c;
  c.detector.dsnu_e = 0.0;
  c.detector.prnu = 0.0;
  c.detector.hot_pixel_fraction = 0.0;
  const SensorNoise noise(c);
  const double K = c.detector.adc_gain_dn_per_e, r = K * c.detector.read_noise_e, offset = c.detector.adc_offset_dn;
  for (const double signal : {0.0, 0.3, 8.0, 17.5, 300.0, 6750.0}) {
    const double mean = noise.dark_mean_e() + static_cast<float>(signal);
    std::vector<double> count(4096, 0.0);
    double n = 0.0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      for (const std::uint16_t code : noise.apply(flat(c, signal), seed, NoiseOptions{}).dn) count[code] += 1.0;
      n += static_cast<double>(c.camera.width_px) * c.camera.height_px;
    }
    const int k0 = std::max(0, static_cast<int>(mean - 12.0 * std::sqrt(mean) - 20.0));
    const int k1 = static_cast<int>(mean + 12.0 * std::sqrt(mean) + 20.0);
    auto cdf_at = [&](double x) {  // P(K k + r z + offset < x)
      double sum = 0.0;
      for (int k = k0; k <= k1; ++k)
        sum += std::exp(-mean + k * std::log(mean) - std::lgamma(k + 1.0)) * 0.5 *
               std::erfc(-(x - offset - K * k) / (r * std::sqrt(2.0)));
      return sum;
    };
    const double sd = std::sqrt(K * K * mean + r * r), centre = offset + K * mean;
    double empirical = 0.0, distance = 0.0;
    for (int code = 0; code < 4096; ++code) {
      empirical += count[static_cast<std::size_t>(code)] / n;
      const double x = code + 0.5;
      if (std::abs(x - centre) > 12.0 * sd) continue;  // both sides 0 or 1 there
      distance = std::max(distance, std::abs(empirical - cdf_at(x)));
    }
    EXPECT_LT(distance, 1.63 / std::sqrt(n)) << "signal " << signal;
    const int below = static_cast<int>(std::floor(centre - 4.0 * sd));
    const int above = static_cast<int>(std::ceil(centre + 4.0 * sd));
    double low = 0.0, high = 0.0;
    for (int code = 0; code <= below; ++code) low += count[static_cast<std::size_t>(code)];
    for (int code = above; code < 4096; ++code) high += count[static_cast<std::size_t>(code)];
    const double low_expected = n * cdf_at(below + 0.5), high_expected = n * (1.0 - cdf_at(above - 0.5));
    EXPECT_NEAR(low, low_expected, 4.0 * std::sqrt(low_expected)) << "signal " << signal;
    EXPECT_NEAR(high, high_expected, 4.0 * std::sqrt(high_expected)) << "signal " << signal;
  }
}

TEST(SensorNoise, ReadNoiseIsGaussianIntoTheTails) {
  // Only read noise: DN - offset = round(N(0, K sigma_r)). Tail fractions test the normal sampler, at a sigma of
  // several DN so that the rounding does not blur the tails.
  SensorConfig c;
  c.detector.read_noise_e = 13.0;
  const SensorNoise noise(c);
  NoiseOptions o;
  o.shot_noise = o.dark = o.fixed_patterns = o.cosmic_rays = false;
  const DigitalImage img = noise.apply(flat(c, 0.0), 7, o);
  const double sigma = c.detector.adc_gain_dn_per_e * c.detector.read_noise_e;  // 3.9 DN
  std::size_t beyond2 = 0, beyond4 = 0;
  double sum2 = 0.0;
  for (auto v : img.dn) {
    const double d = v - c.detector.adc_offset_dn;
    sum2 += d * d;
    beyond2 += std::abs(d) > 2.0 * sigma + 0.5;
    beyond4 += std::abs(d) > 4.0 * sigma + 0.5;
  }
  const double n = static_cast<double>(img.dn.size());
  EXPECT_NEAR(sum2 / n, sigma * sigma + 1.0 / 12.0, 0.01 * sigma * sigma);
  // |d| > 2 sigma + 0.5 DN after rounding: P(|z| > (2 sigma + 0.5 + 0.5)/sigma) + ..., bracketed by the
  // continuous tails at 2 sigma + 0 and 2 sigma + 1 DN.
  auto tail = [&](double x) { return std::erfc(x / (sigma * std::sqrt(2.0))); };
  EXPECT_GT(beyond2 / n, tail(2.0 * sigma + 1.0) * 0.98);
  EXPECT_LT(beyond2 / n, tail(2.0 * sigma) * 1.02);
  const double lo4 = tail(4.0 * sigma + 1.0) * n, hi4 = tail(4.0 * sigma) * n;
  EXPECT_GT(static_cast<double>(beyond4), lo4 - 4.0 * std::sqrt(lo4));
  EXPECT_LT(static_cast<double>(beyond4), hi4 + 4.0 * std::sqrt(hi4));
}

TEST(SensorNoise, FixedPatternsFollowTheSensorSeed) {
  SensorConfig c;
  const SensorNoise a(c), b(c);
  c.sensor_seed = 2;
  const SensorNoise other(c);
  EXPECT_EQ(a.prnu_gain(), b.prnu_gain());
  EXPECT_EQ(a.dsnu_e(), b.dsnu_e());
  EXPECT_NE(a.prnu_gain(), other.prnu_gain());
  // Hot pixels: 0.05 % of 1,048,576 = 524 +/- 23.
  EXPECT_NEAR(static_cast<double>(a.hot_pixels().size()), 524.3, 4 * 23.0);
  for (const auto& h : a.hot_pixels()) {
    EXPECT_GE(h.dark_e, 10.0f * 12.5f * 0.999f);
    EXPECT_LE(h.dark_e, 100.0f * 12.5f * 1.001f);
  }
  // PRNU 1 % rms, DSNU 3 e- rms.
  double s2 = 0, d2 = 0;
  for (std::size_t k = 0; k < a.prnu_gain().size(); ++k) {
    s2 += (a.prnu_gain()[k] - 1.0) * (a.prnu_gain()[k] - 1.0);
    d2 += a.dsnu_e()[k] * a.dsnu_e()[k];
  }
  EXPECT_NEAR(std::sqrt(s2 / a.prnu_gain().size()), 0.01, 0.0002);
  EXPECT_NEAR(std::sqrt(d2 / a.dsnu_e().size()), 3.0, 0.02);
}

TEST(SensorNoise, TemporalNoiseFollowsTheFrameSeed) {
  const SensorConfig c;
  const SensorNoise noise(c);
  const ElectronImage s = flat(c, 50.0);
  EXPECT_EQ(noise.apply(s, 5).dn, noise.apply(s, 5).dn);
  EXPECT_NE(noise.apply(s, 5).dn, noise.apply(s, 6).dn);
}

// The AVX2 path gives the scalar loop's frame bit for bit, over every branch of a pixel: the sky, dim lit pixels
// with a fraction above their table, the one-normal range from its edge up, the full well and the ADC's top, hot
// pixels, cosmic rays, a NaN and negative signals, for three frame seeds.
TEST(SensorNoise, TheVectorPathGivesTheScalarFrame) {
  if (!SensorNoise::vector_path_available()) GTEST_SKIP() << "no AVX2 on this CPU";
  SensorConfig c;
  c.detector.cosmic_ray_rate_cm2_s = 100.0;
  const SensorNoise noise(c);
  ElectronImage s = flat(c, 0.0);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> log_e(-4.0, 5.0);
  for (std::size_t k = 0; k < s.e.size(); ++k) {
    if (k % 2) s.e[k] = static_cast<float>(std::pow(10.0, log_e(rng)));  // the sky between them
  }
  const float edges[] = {17.5f, 29.999f, 30.0f, 30.001f, 1.0e-30f, -3.0f, std::nanf(""), 2e5f};
  for (std::size_t i = 0; i < std::size(edges); ++i) s.e[1000 + 2 * i] = edges[i];
  NoiseOptions scalar;
  scalar.vectorised = false;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    NoiseReport rv, rs;
    const DigitalImage v = noise.apply(s, seed, {}, &rv), w = noise.apply(s, seed, scalar, &rs);
    std::size_t differ = 0;
    for (std::size_t k = 0; k < v.dn.size(); ++k) differ += v.dn[k] != w.dn[k];
    EXPECT_EQ(differ, 0u) << "seed " << seed;
    EXPECT_EQ(rv.saturated_pixels, rs.saturated_pixels);
    EXPECT_GT(rv.cosmic_ray_hits, 0);
  }
}

// With AVX-512, runs of eight sky pixels are drawn at once: the frame is AVX2's and the scalar loop's bit for bit, on
// a mostly dark frame (runs of every length between lit pixels, the default sensor's hot pixels among them, no cosmic
// rays: those keep the groups of four), for three frame seeds.
TEST(SensorNoise, TheWidePathGivesTheScalarFrame) {
  if (!SensorNoise::wide_path_available()) GTEST_SKIP() << "no AVX-512 on this CPU";
  const SensorConfig c;
  const SensorNoise noise(c);
  ASSERT_FALSE(noise.hot_pixels().empty());
  ElectronImage s = flat(c, 0.0);
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> log_e(-4.0, 5.0);
  std::geometric_distribution<int> gap(0.05);  // sky runs of 0 to ~100 pixels
  for (std::size_t k = gap(rng); k < s.e.size(); k += 1 + gap(rng))
    s.e[k] = static_cast<float>(std::pow(10.0, log_e(rng)));
  NoiseOptions four, scalar;
  four.wide = false;
  scalar.vectorised = false;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const DigitalImage wide = noise.apply(s, seed), v4 = noise.apply(s, seed, four), w = noise.apply(s, seed, scalar);
    std::size_t differ4 = 0, differ = 0;
    for (std::size_t k = 0; k < wide.dn.size(); ++k) differ4 += wide.dn[k] != v4.dn[k], differ += wide.dn[k] != w.dn[k];
    EXPECT_EQ(differ4, 0u) << "seed " << seed;
    EXPECT_EQ(differ, 0u) << "seed " << seed;
  }
}

TEST(SensorNoise, HotPixelsStandOut) {
  const SensorConfig c;
  const SensorNoise noise(c);
  const DigitalImage dark = noise.apply(flat(c, 0.0), 9);
  double hot_mean = 0.0;
  for (const auto& h : noise.hot_pixels()) hot_mean += dark.dn[h.index];
  hot_mean /= noise.hot_pixels().size();
  // Log-uniform 10-100x of 12.5 e-: mean factor 39.1, i.e. ~489 e- = 147 DN above the offset.
  EXPECT_NEAR(hot_mean - c.detector.adc_offset_dn, 0.3 * 12.5 * 90.0 / std::log(10.0), 15.0);
}

TEST(SensorNoise, SaturationClipsAndIsCounted) {
  const SensorConfig c;
  const SensorNoise noise(c);
  ElectronImage s = flat(c, 0.0);
  for (int k = 0; k < 10; ++k) s.at(100 + k, 100) = 1e6f;
  NoiseReport report;
  const DigitalImage img = noise.apply(s, 1, {}, &report);
  // Full well 13.5 ke- * 0.3 DN/e- + 100 = 4150 DN exceeds the 12-bit range: the ADC clips at 4095.
  for (int k = 0; k < 10; ++k) EXPECT_EQ(img.at(100 + k, 100), 4095);
  EXPECT_EQ(report.saturated_pixels, 10);
}

TEST(SensorNoise, CosmicRaysAtTheConfiguredRate) {
  SensorConfig c;
  c.detector.cosmic_ray_rate_cm2_s = 100.0;  // 0.317 cm^2 * 0.1 s * 100 = 3.2 hits per frame
  const SensorNoise noise(c);
  int hits = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    NoiseReport r;
    noise.apply(flat(c, 0.0), seed, {}, &r);
    hits += r.cosmic_ray_hits;
  }
  const double expected = 100 * 100.0 * std::pow(1024 * 5.5e-4, 2) * 0.1;
  EXPECT_NEAR(hits, expected, 4.0 * std::sqrt(expected));
}

}  // namespace
}  // namespace starfix::render
