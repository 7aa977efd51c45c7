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

  // Poisson(dark_mean) cumulative table up to where the remaining tail is below 1e-16, and a guide table so that a
  // uniform u finds its k in about one step.
  double p = std::exp(-dark_mean_e_), cdf = p;
  dark_cdf_.push_back(cdf);
  for (int k = 1; 1.0 - cdf > 1e-16 && k < 60000; ++k) {
    p *= dark_mean_e_ / k;
    cdf += p;
    dark_cdf_.push_back(cdf);
  }
  dark_cdf_.back() = 1.0;
  dark_guide_.resize(kGuideSize);
  std::size_t k = 0;
  for (int g = 0; g < kGuideSize; ++g) {
    const double u = static_cast<double>(g) / kGuideSize;
    while (dark_cdf_[k] <= u) ++k;
    dark_guide_[g] = static_cast<std::uint16_t>(std::min<std::size_t>(k, 65535));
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
  auto stripe = [&](int s) {
    detail::Xoshiro256 rng(detail::mix_seed(frame_seed, static_cast<std::uint64_t>(s)));
    const detail::Ziggurat normal;
    const int y0 = s * h_ / kStripes, y1 = (s + 1) * h_ / kStripes;
    // The stripe's hot pixels in index order: a cursor instead of a search per hot pixel.
    auto next_hot = std::lower_bound(hot_.begin(), hot_.end(), y0 * w_,
                                     [](const HotPixel& hp, std::int32_t idx) { return hp.index < idx; });
    int n_saturated = 0;  // local: a shared counter would bounce its cache line between the threads
    for (std::size_t k = static_cast<std::size_t>(y0) * w_; k < static_cast<std::size_t>(y1) * w_; ++k) {
      double mean_signal = signal.e[k] + (cosmic.empty() ? 0.0f : cosmic[k]);
      double e = 0.0;
      if (mean_signal > 0.0 && o.fixed_patterns) mean_signal *= prnu_gain_[k];
      const bool hot = o.fixed_patterns && is_hot_[k];
      double mean_dark = o.dark ? dark_mean_e_ : 0.0;
      if (hot) {
        const double hot_e = (next_hot++)->dark_e;  // the cursor moves on at every hot pixel
        if (o.dark) mean_dark = hot_e;
      }
      if (!o.shot_noise) {
        e = std::max(mean_signal, 0.0) + mean_dark;
      } else if (mean_signal > 0.0 || (o.dark && hot)) {
        // The signal's and the dark charge's shot noise in one draw: a sum of independent Poisson variables is
        // Poisson of the summed mean.
        e = detail::poisson_pixel(rng, normal, std::max(mean_signal, 0.0) + mean_dark);
      } else if (o.dark) {
        // The sky: the constant dark rate from its tabulated distribution.
        const double u = rng.uniform();
        std::size_t j = dark_guide_[static_cast<std::size_t>(u * kGuideSize)];
        while (dark_cdf_[j] <= u) ++j;
        e = static_cast<double>(j);
      }
      if (o.dark && o.fixed_patterns) e += dsnu_e_[k];
      e = std::clamp(e, 0.0, d.full_well_e);
      double dn = K * e + d.adc_offset_dn;
      if (o.read_noise) dn += read_dn * normal(rng);
      // Round half up by truncation after clamping (non-negative): cheaper than a libm rounding call per pixel.
      const auto code = static_cast<std::uint16_t>(std::clamp(dn, 0.0, max_dn_) + 0.5);
      n_saturated += code >= max_dn_;
      out.dn[k] = code;
    }
    saturated[s] = n_saturated;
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
