#include "starfix/render/noise.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "random.hpp"

namespace starfix::render {

namespace {
constexpr int kStripes = 4;  // fixed partition of rows: results do not depend on the thread count
constexpr int kGuideSize = 1024;
}  // namespace

// One stripe of the noise model: pixels [k0, k1) from their own stream; returns the saturated pixels.
struct SensorNoise::PixelLoop {
  const float* signal_e;
  const float* cosmic_e;  // null without cosmic rays
  const float* prnu_gain;
  const float* dsnu_e;
  const std::uint8_t* is_hot;
  const PoissonTable* tables;  // Poisson(dark_mean_e + j); none when the dark mean is in the one-normal range
  std::size_t n_tables;
  std::uint16_t* dn;
  double dark_mean_e, full_well_e, K, offset_dn, read_dn, max_dn;

  static double draw(const PoissonTable& t, double u) {
    std::size_t j = t.guide[static_cast<std::size_t>(u * kGuideSize)];
    while (t.cdf[j] <= u) ++j;
    return static_cast<double>(j);
  }

  // Every effect off (an ideal detector): the general loop's arithmetic alone, for the vectoriser.
  int run_noiseless(std::size_t k0, std::size_t k1) const {
    const PixelLoop p = *this;
    int n_saturated = 0;
    for (std::size_t k = k0; k < k1; ++k) {
      const double e = std::min(std::max(static_cast<double>(p.signal_e[k]), 0.0), p.full_well_e);
      const auto code = static_cast<std::uint16_t>(std::min(std::max(p.K * e + p.offset_dn, 0.0), p.max_dn) + 0.5);
      n_saturated += code >= p.max_dn;
      p.dn[k] = code;
    }
    return n_saturated;
  }

  template <bool kAllOn>
  int run(std::size_t k0, std::size_t k1, std::uint64_t seed, const HotPixel* next_hot, const NoiseOptions& o) const {
    const PixelLoop p = *this;  // by value: nothing the loop stores can alias it
    const bool shot = kAllOn || o.shot_noise, dark = kAllOn || o.dark, fixed = kAllOn || o.fixed_patterns,
               read = kAllOn || o.read_noise;
    detail::Xoshiro256 rng(seed);
    const detail::Ziggurat normal;
    int n_saturated = 0;  // local: a shared counter would bounce its cache line between the threads
    for (std::size_t k = k0; k < k1; ++k) {
      double mean_signal = p.signal_e[k] + (p.cosmic_e ? p.cosmic_e[k] : 0.0f);
      double e = 0.0;
      if (mean_signal > 0.0 && fixed) mean_signal *= p.prnu_gain[k];
      const bool hot = fixed && p.is_hot[k];
      double mean_dark = dark ? p.dark_mean_e : 0.0;
      if (hot) {
        const double hot_e = (next_hot++)->dark_e;  // the cursor moves on at every hot pixel
        if (dark) mean_dark = hot_e;
      }
      if (!shot) {
        e = std::max(mean_signal, 0.0) + mean_dark;
      } else if (mean_signal > 0.0 || (dark && hot)) {
        // The signal's and the dark charge's shot noise in one draw: a sum of independent Poisson variables is
        // Poisson of the summed mean. A dim ordinary pixel splits that mean into dark + j, tabulated, and the
        // fraction above (< 1), by inversion: the inversion of the whole mean took ~mean steps, each a division.
        const double mean = std::max(mean_signal, 0.0) + mean_dark;
        if (dark && !hot && mean < detail::kOneNormalPoissonMin && p.n_tables > 0) {
          const double extra = mean - p.dark_mean_e;
          const auto j = std::min(static_cast<std::size_t>(extra), p.n_tables - 1);
          e = draw(p.tables[j], rng.uniform()) + detail::poisson(rng, extra - static_cast<double>(j));
        } else {
          e = detail::poisson_pixel(rng, normal, mean);
        }
      } else if (dark) {
        // The sky: the constant dark rate from its tabulated distribution (or one normal if it is that large).
        e = p.n_tables > 0 ? draw(p.tables[0], rng.uniform()) : detail::poisson_pixel(rng, normal, p.dark_mean_e);
      }
      if (dark && fixed) e += p.dsnu_e[k];
      e = std::clamp(e, 0.0, p.full_well_e);
      double v = p.K * e + p.offset_dn;
      if (read) v += p.read_dn * normal(rng);
      // Round half up by truncation after clamping (non-negative): cheaper than a libm rounding call per pixel.
      const auto code = static_cast<std::uint16_t>(std::clamp(v, 0.0, p.max_dn) + 0.5);
      n_saturated += code >= p.max_dn;
      p.dn[k] = code;
    }
    return n_saturated;
  }
};

SensorNoise::SensorNoise(const SensorConfig& c) : c_(c), w_(c.camera.width_px), h_(c.camera.height_px) {
  const auto& d = c.detector;
  const std::size_t n = static_cast<std::size_t>(w_) * h_;
  dark_mean_e_ = d.dark_current_e_s * d.exposure_s;
  max_dn_ = std::ldexp(1.0, d.adc_bits) - 1.0;

  detail::Xoshiro256 rng(detail::mix_seed(c.sensor_seed, 0x5e5));
  const detail::Ziggurat normal;
  prnu_gain_.resize(n);
  dsnu_e_.resize(n);
  is_hot_.assign(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    prnu_gain_[k] = static_cast<float>(std::max(0.0, 1.0 + d.prnu * normal(rng)));
    dsnu_e_[k] = static_cast<float>(d.dsnu_e * normal(rng));
    if (rng.uniform() < d.hot_pixel_fraction) {
      // Hot pixels: 10-100x the dark current, log-uniform (many mildly hot, a few very hot).
      const double f =
          d.hot_pixel_min_factor * std::pow(d.hot_pixel_max_factor / d.hot_pixel_min_factor, rng.uniform());
      hot_.push_back({static_cast<std::int32_t>(k), static_cast<float>(dark_mean_e_ * f)});
      is_hot_[k] = 1;
    }
  }

  // Poisson(dark_mean + j) below the one-normal range: each a cumulative table up to where the remaining tail is
  // below 1e-16, and a guide table so that a uniform u finds its k in about one step.
  for (int j = 0; dark_mean_e_ + j < detail::kOneNormalPoissonMin; ++j) {
    const double mean = dark_mean_e_ + j;
    PoissonTable t;
    double p = std::exp(-mean), cdf = p;
    t.cdf.push_back(cdf);
    // Past the mode the terms fall geometrically; the sum may stall a rounding step below 1, so stop on the term.
    for (int k = 1; 1.0 - cdf > 1e-16 && (k <= mean || p > 1e-17); ++k) {
      p *= mean / k;
      cdf += p;
      t.cdf.push_back(cdf);
    }
    t.cdf.back() = 1.0;
    t.guide.resize(kGuideSize);
    std::size_t k = 0;
    for (int g = 0; g < kGuideSize; ++g) {
      const double u = static_cast<double>(g) / kGuideSize;
      while (t.cdf[k] <= u) ++k;
      t.guide[g] = static_cast<std::uint16_t>(k);
    }
    tables_.push_back(std::move(t));
  }
}

DigitalImage SensorNoise::apply(const ElectronImage& signal, std::uint64_t frame_seed, const NoiseOptions& o,
                                NoiseReport* report) const {
  if (signal.width != w_ || signal.height != h_)
    throw std::invalid_argument("SensorNoise: image size differs from the sensor");
  const auto& d = c_.detector;
  const std::size_t n = static_cast<std::size_t>(w_) * h_;
  DigitalImage out{w_, h_, std::vector<std::uint16_t>(n)};

  // Cosmic rays: straight tracks of deposited charge, added to the expected signal of the frame.
  std::vector<float> cosmic;
  int hits = 0;
  if (o.cosmic_rays && d.cosmic_ray_rate_cm2_s > 0.0) {
    detail::Xoshiro256 rng(detail::mix_seed(frame_seed, 0xc05));
    const double area_cm2 = (w_ * d.pixel_pitch_um * 1e-4) * (h_ * d.pixel_pitch_um * 1e-4);
    hits = detail::poisson(rng, d.cosmic_ray_rate_cm2_s * area_cm2 * d.exposure_s);
    cosmic.assign(n, 0.0f);
    for (int h = 0; h < hits; ++h) {
      const double x0 = rng.uniform() * w_, y0 = rng.uniform() * h_;
      const double angle = rng.uniform() * 2.0 * M_PI, length = 1.0 + 14.0 * rng.uniform();
      const double charge = 500.0 + 4500.0 * rng.uniform();
      const int steps = static_cast<int>(std::ceil(length * 2.0));
      for (int s = 0; s < steps; ++s) {
        const double t = (s + 0.5) / steps * length;
        const int x = static_cast<int>(x0 + t * std::cos(angle)), y = static_cast<int>(y0 + t * std::sin(angle));
        if (x >= 0 && x < w_ && y >= 0 && y < h_)
          cosmic[static_cast<std::size_t>(y) * w_ + x] += static_cast<float>(charge / steps);
      }
    }
  }

  const double K = d.adc_gain_dn_per_e;
  const double read_dn = K * d.read_noise_e;
  std::vector<int> saturated(kStripes, 0);
  // The pixel loop reads only locals: through members and captured references the compiler reloaded every
  // pointer at each pixel (the output store may alias them). Its random stream is the same in every variant.
  const PixelLoop loop{signal.e.data(),
                       cosmic.empty() ? nullptr : cosmic.data(),
                       prnu_gain_.data(),
                       dsnu_e_.data(),
                       is_hot_.data(),
                       tables_.data(),
                       tables_.size(),
                       out.dn.data(),
                       dark_mean_e_,
                       d.full_well_e,
                       K,
                       d.adc_offset_dn,
                       read_dn,
                       max_dn_};
  const bool all_on = o.shot_noise && o.dark && o.fixed_patterns && o.read_noise;
  const bool all_off = !o.shot_noise && !o.dark && !o.fixed_patterns && !o.read_noise && cosmic.empty();
  auto stripe = [&](int s) {
    const int y0 = s * h_ / kStripes, y1 = (s + 1) * h_ / kStripes;
    // The stripe's hot pixels in index order: a cursor instead of a search per hot pixel.
    const HotPixel* next_hot =
        hot_.data() + (std::lower_bound(hot_.begin(), hot_.end(), y0 * w_,
                                        [](const HotPixel& hp, std::int32_t idx) { return hp.index < idx; }) -
                       hot_.begin());
    const std::size_t k0 = static_cast<std::size_t>(y0) * w_, k1 = static_cast<std::size_t>(y1) * w_;
    const std::uint64_t seed = detail::mix_seed(frame_seed, static_cast<std::uint64_t>(s));
    // The usual case with every effect on, compiled without its tests; any other mix tests them at each pixel.
    saturated[s] = all_on    ? loop.run<true>(k0, k1, seed, next_hot, o)
                   : all_off ? loop.run_noiseless(k0, k1)
                             : loop.run<false>(k0, k1, seed, next_hot, o);
  };
  std::thread worker([&] {
    for (int s = 1; s < kStripes; s += 2) stripe(s);
  });
  for (int s = 0; s < kStripes; s += 2) stripe(s);
  worker.join();

  if (report) {
    report->cosmic_ray_hits = hits;
    report->saturated_pixels = 0;
    for (int v : saturated) report->saturated_pixels += v;
  }
  return out;
}

}  // namespace starfix::render
