#pragma once
// The detector: EMVA 1288 linear camera model. Fixed patterns (DSNU, PRNU, hot pixels) come from the sensor seed
// and stay with the sensor; temporal noise (photon and dark shot noise, read noise, cosmic rays) from a frame
// seed, so a sequence is reproducible bit for bit.
//   e_i  = Poisson(S_i (1 + PRNU_i)) + Poisson(mu_dark,i) + DSNU_i   (+ cosmic-ray deposits), clipped to full well
//   DN_i = round(K e_i + offset + N(0, (K sigma_read)^2)), clipped to [0, 2^bits - 1]
#include <cstdint>
#include <memory>
#include <vector>

#include "starfix/core/sensor_config.hpp"
#include "starfix/render/rasterizer.hpp"

namespace starfix::render {

namespace detail {
class SkyQuantile;
}

struct DigitalImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint16_t> dn;  // dn[y * width + x]
  std::uint16_t at(int x, int y) const { return dn[static_cast<std::size_t>(y) * width + x]; }
};

struct NoiseOptions {
  bool shot_noise = true;
  bool dark = true;            // dark current (and its shot noise)
  bool fixed_patterns = true;  // PRNU, DSNU and hot pixels; false = a perfectly calibrated sensor
  bool read_noise = true;
  bool cosmic_rays = true;  // at the configured rate (0 = none)
  // Four pixels at a time where the CPU has AVX2 (the same frame bit for bit; false: the scalar loop, to compare).
  bool vectorised = true;
  // And eight sky pixels at once where it has AVX-512 (the same frame again; false: AVX2's groups alone).
  bool wide = true;
};

struct NoiseReport {
  int cosmic_ray_hits = 0;
  int saturated_pixels = 0;
};

class SensorNoise {
 public:
  explicit SensorNoise(const SensorConfig& c);

  // Expected electrons (background and stars) -> digital numbers, for one frame seed.
  DigitalImage apply(const ElectronImage& signal_e, std::uint64_t frame_seed, const NoiseOptions& o = {},
                     NoiseReport* report = nullptr) const;

  // The fixed patterns, for tests and for dark/flat calibration.
  const std::vector<float>& prnu_gain() const { return prnu_gain_; }
  const std::vector<float>& dsnu_e() const { return dsnu_e_; }
  struct HotPixel {
    std::int32_t index;
    float dark_e;  // mean dark electrons per exposure
  };
  const std::vector<HotPixel>& hot_pixels() const { return hot_; }
  double dark_mean_e() const { return dark_mean_e_; }
  // Whether apply() draws four pixels at a time on this CPU (AVX2; NoiseOptions::vectorised).
  static bool vector_path_available();
  static bool wide_path_available();  // AVX-512 (NoiseOptions::wide)
  double max_dn() const { return max_dn_; }

 private:
  struct PixelLoop;
  SensorConfig c_;
  int w_, h_;
  double dark_mean_e_ = 0.0, max_dn_ = 0.0;
  double merged_max_e_ = 0.0;     // the largest mean whose charge and read noise are drawn as one normal
  std::vector<float> prnu_gain_;  // 1 + PRNU_i
  std::vector<float> dsnu_e_;     // fixed dark offset per pixel, e-
  std::vector<HotPixel> hot_;     // sorted by index
  std::vector<std::uint8_t> is_hot_;
  // Inversion tables for Poisson(dark_mean_e_ + j), j = 0 .. n_tables_ - 1, below the one-normal range: the first
  // is the constant-rate background of every ordinary pixel, the others the dim lit ones (limb glow, star wings),
  // which draw Poisson(dark + j) from a table and the fraction above j by inversion (a sum of independent
  // Poissons). Flat, table_stride_ entries a table.
  std::size_t n_tables_ = 0, table_stride_ = 0;
  std::vector<double> table_cdf_;  // [j * table_stride_ + k], padded with 1
  // The guide, entry [j * 1024 + g] in 32 bytes (4 doubles, 32-byte aligned from guide_entry_offset_): the cdf at
  // its k and at k + 1, and k, the first with cdf > g / 1024. One load a lane for the vector code's first two steps.
  std::vector<double> guide_entries_;
  std::size_t guide_entry_offset_ = 0;
  // A sky pixel's dark charge and read noise as one deviate: the inverse of their joint distribution function,
  // tabulated once per process for the sensor (null where it cannot be verified: the two are then drawn apart).
  std::shared_ptr<const detail::SkyQuantile> sky_;
};

}  // namespace starfix::render
