#pragma once
// The detector's pixel loop (noise.cpp), shared with its vector versions (noise_vector.inc). Internal to render.
//
// Every pixel k draws from the frame's counter-based stream (random.hpp): word 3k is the uniform of its table or of
// its inversion, word 3k + 1 the uniform of the fraction above its table or the normal of a large mean, word 3k + 2
// the normal of its read noise; a ziggurat rejection (~1.2 % of the normals) continues from a stream of the pixel's
// own. A sky pixel (nothing lit, not hot) with the sensor's sky table takes its dark charge and read noise together
// from word 3k alone (sky_quantile.hpp). A pixel's value is then a function of the frame seed and its index alone: the
// vector code draws four pixels at once, and a seed gives the same frame whatever the thread count, the vector width or
// the CPU.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "random.hpp"
#include "sky_quantile.hpp"
#include "starfix/render/noise.hpp"

namespace starfix::render {

inline constexpr std::size_t kGuideSize = 1024;

struct SensorNoise::PixelLoop {
  const float* signal_e;
  const float* cosmic_e;  // null without cosmic rays
  const float* prnu_gain;
  const float* dsnu_e;
  const std::uint8_t* is_hot;
  // Poisson(dark_mean_e + j), j < n_tables (none when the dark mean is in the one-normal range): table_stride
  // cumulative probabilities each (padded with 1) and kGuideSize guide entries, the first k with cdf > g / kGuideSize.
  const double* table_cdf;
  const double* guide_entries;  // per guide entry: the cdf at its k and at k + 1, and k (32-byte aligned, 4 doubles)
  const double* sky_cells;      // the sky's joint table (sky_quantile.hpp), null without one
  std::size_t n_tables, table_stride;
  const detail::Ziggurat* normal;
  std::uint16_t* dn;
  double dark_mean_e, full_well_e, K, offset_dn, read_dn, max_dn;
  // A bright ordinary pixel (mean from the one-normal range to merged_max_e, clear of the full well) takes its charge
  // and read noise (variance read_var_e) as one normal deviate (random.hpp's one_normal_sum); 0: never.
  double read_var_e, merged_max_e;

  // The words of a pixel past its three, from a xoshiro stream seeded by the pixel's index (made at the first use).
  class MoreWords {
   public:
    using result_type = std::uint64_t;
    MoreWords(std::uint64_t key, std::size_t k) : key_(key), k_(k) {}
    static constexpr result_type min() { return 0; }
    static constexpr result_type max() { return ~0ULL; }
    result_type operator()() {
      if (!rng_) rng_.emplace(detail::counter_word(key_ ^ 0x6d6f7265ULL, k_));
      return (*rng_)();
    }

   private:
    std::uint64_t key_;
    std::size_t k_;
    std::optional<detail::Xoshiro256> rng_;
  };

  double draw(std::size_t j, double u) const {
    const double* entry = guide_entries + 4 * (j * kGuideSize + static_cast<std::size_t>(u * kGuideSize));
    std::size_t k = static_cast<std::size_t>(entry[2]);
    const double* cdf = table_cdf + j * table_stride;
    while (cdf[k] <= u) ++k;
    return static_cast<double>(k);
  }

  // Poisson(mean) of a mean the tables do not cover (a hot pixel, a detector without dark charge).
  double shot(double mean, std::uint64_t w0, std::uint64_t w1, MoreWords& more) const {
    if (mean <= 0.0) return 0.0;
    if (mean >= detail::kOneNormalPoissonMin) return detail::one_normal_poisson(mean, normal->from(w1, more));
    const double u = detail::uniform52(w0);
    if (u < 1.0 - mean - 0x1p-50) return 0.0;  // P(0) = e^-mean >= 1 - mean (random.hpp)
    return detail::poisson_inversion(mean, u, std::exp(-mean));
  }

  // The digital number of pixel k for the frame stream `key`; a hot pixel moves the cursor on.
  template <bool kAllOn>
  std::uint16_t pixel(std::size_t k, std::uint64_t key, const HotPixel*& next_hot, const NoiseOptions& o) const {
    const bool shot_noise = kAllOn || o.shot_noise, dark = kAllOn || o.dark, fixed = kAllOn || o.fixed_patterns,
               read = kAllOn || o.read_noise;
    const std::uint64_t w0 = detail::counter_word(key, 3 * k), w1 = detail::counter_word(key, 3 * k + 1),
                        w2 = detail::counter_word(key, 3 * k + 2);
    MoreWords more(key, k);
    double mean_signal = signal_e[k] + (cosmic_e ? cosmic_e[k] : 0.0f);
    double e = 0.0;
    if (mean_signal > 0.0 && fixed) mean_signal *= prnu_gain[k];
    const bool hot = fixed && is_hot[k];
    double mean_dark = dark ? dark_mean_e : 0.0;
    if (hot) {
      const double hot_e = (next_hot++)->dark_e;  // the cursor moves on at every hot pixel
      if (dark) mean_dark = hot_e;
    }
    // The sky: its dark charge and read noise as one deviate, K k + r z in DN (the charge never near the well).
    if (sky_cells && dark && shot_noise && read && !hot && !(mean_signal > 0.0)) return code(sky_dn(k, w0, fixed));
    if (!shot_noise) {
      e = std::max(mean_signal, 0.0) + mean_dark;
    } else if (mean_signal > 0.0 || (dark && hot)) {
      // The signal's and the dark charge's shot noise in one draw: a sum of independent Poisson variables is
      // Poisson of the summed mean. A dim ordinary pixel splits that mean into dark + j, tabulated, and the
      // fraction f above (< 1), by inversion from e^-f.
      const double mean = std::max(mean_signal, 0.0) + mean_dark;
      if (dark && !hot && mean < detail::kOneNormalPoissonMin && n_tables > 0) {
        const double extra = mean - dark_mean_e;
        const auto j = std::min(static_cast<std::size_t>(extra), n_tables - 1);
        const double f = extra - static_cast<double>(j);
        const int n = detail::poisson_inversion(f, detail::uniform52(w1), detail::exp_neg_unit(f));
        if (sky_cells && read && j == 0) {
          // The glow's faint band: the sky's deviate (dark charge and read noise) and the fraction's electrons.
          return code(sky_dn(k, w0, fixed) + K * n);
        }
        e = draw(j, detail::uniform52(w0)) + n;
      } else if (read && !hot && mean >= detail::kOneNormalPoissonMin && mean <= merged_max_e) {
        // The Earth's disk, a flat field: the charge and the read noise as one normal, no clamp within reach.
        double x = detail::one_normal_sum(mean, read_var_e, normal->from(w1, more));
        if (dark && fixed) x += dsnu_e[k];
        return code(K * x + offset_dn);
      } else {
        e = shot(mean, w0, w1, more);
      }
    } else if (dark) {
      // The sky: the constant dark rate from its tabulated distribution (or one normal if it is that large).
      e = n_tables > 0 ? draw(0, detail::uniform52(w0)) : shot(dark_mean_e, w0, w1, more);
    }
    e = std::clamp(e, 0.0, full_well_e);
    // The DSNU after the clamp: an offset of the pixel's signal chain, not charge; clipped at zero charge it would
    // differ between a dark frame (~0 e-) and a lit one, and the darks could not measure it.
    if (dark && fixed) e += dsnu_e[k];
    double v = K * e + offset_dn;
    if (read) v += read_dn * normal->from(w2, more);
    return code(v);
  }

  // The ADC's code: rounded half up by truncation after clamping (non-negative), cheaper than a libm rounding call.
  std::uint16_t code(double v) const { return static_cast<std::uint16_t>(std::clamp(v, 0.0, max_dn) + 0.5); }
  // The sky table's value of pixel k in DN before rounding: the offset, the DSNU and the deviate of word w0.
  double sky_dn(std::size_t k, std::uint64_t w0, bool fixed) const {
    return (fixed ? K * dsnu_e[k] : 0.0) + offset_dn + detail::sky_quantile(sky_cells, w0);
  }

  template <bool kAllOn>
  void run(std::size_t k0, std::size_t k1, std::uint64_t key, const HotPixel* next_hot, const NoiseOptions& o) const {
    for (std::size_t k = k0; k < k1; ++k) dn[k] = pixel<kAllOn>(k, key, next_hot, o);
  }

  // Every effect on, four pixels at a time; a pixel off the vector path (hot, a ziggurat rejection, a long table
  // or inversion step) is redone by pixel<true>, so that the frame is the scalar loop's bit for bit.
  void run_avx2(std::size_t k0, std::size_t k1, std::uint64_t key, const HotPixel* next_hot) const;
  static bool has_avx2();
  // The same with AVX-512: eight sky pixels at once where nothing is lit and none is hot (the rest as run_avx2).
  void run_avx512(std::size_t k0, std::size_t k1, std::uint64_t key, const HotPixel* next_hot) const;
  static bool has_avx512();

  // Every effect off (an ideal detector): the general loop's arithmetic alone, for the vectoriser.
  void run_noiseless(std::size_t k0, std::size_t k1) const {
    for (std::size_t k = k0; k < k1; ++k) {
      const double e = std::min(std::max(static_cast<double>(signal_e[k]), 0.0), full_well_e);
      dn[k] = static_cast<std::uint16_t>(std::min(std::max(K * e + offset_dn, 0.0), max_dn) + 0.5);
    }
  }
};

}  // namespace starfix::render
