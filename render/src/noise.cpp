#include "starfix/render/noise.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "noise_loop.hpp"
#include "random.hpp"

namespace starfix::render {

namespace {
constexpr int kStripes = 4;  // rows in four stripes, two to each of two threads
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

  // Poisson(dark_mean + j) below the one-normal range: each a cumulative table up to where the remaining tail is
  // below 1e-16, and a guide table so that a uniform u finds its k in about one step.
  std::vector<std::vector<double>> cdfs;
  for (int j = 0; dark_mean_e_ + j < detail::kOneNormalPoissonMin; ++j) {
    const double mean = dark_mean_e_ + j;
    std::vector<double> t;
    double p = std::exp(-mean), cdf = p;
    t.push_back(cdf);
    // Past the mode the terms fall geometrically; the sum may stall a rounding step below 1, so stop on the term.
    for (int k = 1; 1.0 - cdf > 1e-16 && (k <= mean || p > 1e-17); ++k) {
      p *= mean / k;
      cdf += p;
      t.push_back(cdf);
    }
    t.back() = 1.0;
    cdfs.push_back(std::move(t));
  }
  n_tables_ = cdfs.size();
  for (const auto& t : cdfs) table_stride_ = std::max(table_stride_, t.size());
  table_cdf_.assign(n_tables_ * table_stride_, 1.0);
  guide_entries_.assign(4 * n_tables_ * kGuideSize + 4, 0.0);
  guide_entry_offset_ = (32 - reinterpret_cast<std::uintptr_t>(guide_entries_.data()) % 32) % 32 / sizeof(double);
  for (std::size_t j = 0; j < n_tables_; ++j) {
    std::copy(cdfs[j].begin(), cdfs[j].end(), table_cdf_.begin() + static_cast<std::ptrdiff_t>(j * table_stride_));
    std::size_t k = 0;
    for (std::size_t g = 0; g < kGuideSize; ++g) {
      const double u = static_cast<double>(g) / kGuideSize;
      while (cdfs[j][k] <= u) ++k;
      double* entry = guide_entries_.data() + guide_entry_offset_ + 4 * (j * kGuideSize + g);
      entry[0] = table_cdf_[j * table_stride_ + k];
      entry[1] = table_cdf_[j * table_stride_ + std::min(k + 1, table_stride_ - 1)];
      entry[2] = static_cast<double>(k);
    }
  }
  // A bright pixel's charge and read noise as one normal where its mean m is clear of the well: m + 20 sqrt(m) + 20
  // below it, i.e. sqrt(m) < sqrt(full_well + 80) - 10 (a read noise of 0: never, the charge stays integer).
  const double root = std::sqrt(d.full_well_e + 80.0) - 10.0;
  merged_max_e_ = d.read_noise_e > 0.0 && root > 0.0 ? root * root : 0.0;
  // The sky's joint table of dark charge and read noise (sky_quantile.hpp), where it verifies and the full well is
  // out of the charge's reach (its pixels skip the clamp at the well: dark + 1 e- at 20 sigma and more).
  const double reach_e = dark_mean_e_ + 1.0 + 20.0 * std::sqrt(dark_mean_e_ + 1.0) + 20.0;
  if (d.full_well_e > reach_e)
    sky_ = detail::SkyQuantile::shared(dark_mean_e_, d.adc_gain_dn_per_e, d.adc_gain_dn_per_e * d.read_noise_e);
}

bool SensorNoise::vector_path_available() {
  return PixelLoop::has_avx2();
}
bool SensorNoise::wide_path_available() {
  return PixelLoop::has_avx512();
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
  const detail::Ziggurat normal;
  // The pixel loop reads only locals: through members and captured references the compiler reloaded every
  // pointer at each pixel (the output store may alias them).
  const PixelLoop loop{signal.e.data(),
                       cosmic.empty() ? nullptr : cosmic.data(),
                       prnu_gain_.data(),
                       dsnu_e_.data(),
                       is_hot_.data(),
                       table_cdf_.data(),
                       guide_entries_.data() + guide_entry_offset_,
                       sky_ ? sky_->cells() : nullptr,
                       n_tables_,
                       table_stride_,
                       &normal,
                       out.dn.data(),
                       dark_mean_e_,
                       d.full_well_e,
                       K,
                       d.adc_offset_dn,
                       read_dn,
                       max_dn_,
                       d.read_noise_e * d.read_noise_e,
                       merged_max_e_};
  const bool all_on = o.shot_noise && o.dark && o.fixed_patterns && o.read_noise;
  const bool all_off = !o.shot_noise && !o.dark && !o.fixed_patterns && !o.read_noise && cosmic.empty();
  const bool vector = all_on && n_tables_ > 0 && o.vectorised && PixelLoop::has_avx2();
  const bool wide = vector && o.wide && PixelLoop::has_avx512();
  const std::uint64_t key = detail::mix_seed(frame_seed, 0x9e15e);
  std::vector<int> saturated(kStripes, 0);
  auto stripe = [&](int s) {
    const int y0 = s * h_ / kStripes, y1 = (s + 1) * h_ / kStripes;
    // The stripe's hot pixels in index order: a cursor instead of a search per hot pixel.
    const HotPixel* next_hot =
        hot_.data() + (std::lower_bound(hot_.begin(), hot_.end(), y0 * w_,
                                        [](const HotPixel& hp, std::int32_t idx) { return hp.index < idx; }) -
                       hot_.begin());
    const std::size_t k0 = static_cast<std::size_t>(y0) * w_, k1 = static_cast<std::size_t>(y1) * w_;
    // The usual case with every effect on, compiled without its tests; any other mix tests them at each pixel.
    if (wide)
      loop.run_avx512(k0, k1, key, next_hot);
    else if (vector)
      loop.run_avx2(k0, k1, key, next_hot);
    else if (all_on)
      loop.run<true>(k0, k1, key, next_hot, o);
    else if (all_off)
      loop.run_noiseless(k0, k1);
    else
      loop.run<false>(k0, k1, key, next_hot, o);
    // Counted here, not in the loops: a shared counter would bounce its cache line between the threads.
    const auto top = static_cast<std::uint16_t>(max_dn_);
    saturated[s] = static_cast<int>(std::count_if(out.dn.begin() + static_cast<std::ptrdiff_t>(k0),
                                                  out.dn.begin() + static_cast<std::ptrdiff_t>(k1),
                                                  [top](std::uint16_t v) { return v >= top; }));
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
