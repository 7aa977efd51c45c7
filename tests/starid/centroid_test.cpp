#include "starfix/starid/centroid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "starfix/core/linalg.hpp"
#include "starfix/core/psf.hpp"
#include "starfix/render/noise.hpp"
#include "starfix/render/rasterizer.hpp"
#include "starfix/starid/crlb.hpp"
#include "starfix/starid/extract.hpp"

namespace starfix::starid {
namespace {

constexpr int kSize = 512;
constexpr int kSpacing = 24;

struct Field {
  cv::Mat img;  // DN, CV_32F
  std::vector<render::StarSpot> truth;
};

SensorConfig small_sensor(double sigma) {
  SensorConfig c;
  c.camera.width_px = c.camera.height_px = kSize;
  c.optics.psf_sigma_px = sigma;
  return c;
}

// Stars on a grid at random sub-pixel positions, all with flux_e electrons.
std::vector<render::StarSpot> grid_spots(double flux_e, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> frac(-0.5, 0.5);
  std::vector<render::StarSpot> spots;
  for (int gy = 1; gy * kSpacing < kSize - 12; ++gy)
    for (int gx = 1; gx * kSpacing < kSize - 12; ++gx)
      spots.push_back({gx * kSpacing + frac(rng), gy * kSpacing + frac(rng), flux_e});
  return spots;
}

// Noise-free: DN = K e + offset as floats (no quantisation).
Field noise_free_field(const SensorConfig& c, const std::vector<render::StarSpot>& spots) {
  const auto raster = render::make_cpu_rasterizer(kSize, kSize, c.optics.psf_sigma_px);
  const render::ElectronImage e = raster->draw(spots);
  Field f{cv::Mat(kSize, kSize, CV_32F), spots};
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      f.img.at<float>(y, x) = static_cast<float>(c.detector.adc_gain_dn_per_e * e.at(x, y) + c.detector.adc_offset_dn);
  return f;
}

// The renderer's noise on a calibrated sensor (no PRNU/DSNU/hot pixels, no cosmic rays).
Field noisy_field(const SensorConfig& c, const std::vector<render::StarSpot>& spots, std::uint64_t seed) {
  const auto raster = render::make_cpu_rasterizer(kSize, kSize, c.optics.psf_sigma_px);
  const render::SensorNoise noise(c);
  render::NoiseOptions o;
  o.fixed_patterns = false;
  o.cosmic_rays = false;
  const render::DigitalImage dn = noise.apply(raster->draw(spots), seed, o);
  Field f{cv::Mat(kSize, kSize, CV_32F), spots};
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) f.img.at<float>(y, x) = dn.at(x, y);
  return f;
}

// Stars on a background that rises along y by gradient_e electrons per pixel (the limb glow's shape near a star),
// with the renderer's noise (seed) or noise-free (no seed).
// curvature_e: a curvature along y too, curvature_e (y - middle)^2 / 2 electrons.
Field sloped_field(const SensorConfig& c, const std::vector<render::StarSpot>& spots, double gradient_e,
                   std::optional<std::uint64_t> seed, double curvature_e = 0.0) {
  const auto raster = render::make_cpu_rasterizer(kSize, kSize, c.optics.psf_sigma_px);
  render::ElectronImage e = raster->draw(spots);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      e.at(x, y) += static_cast<float>(gradient_e * y + 0.5 * curvature_e * (y - kSize / 2) * (y - kSize / 2));
  Field f{cv::Mat(kSize, kSize, CV_32F), spots};
  if (!seed) {
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x)
        f.img.at<float>(y, x) =
            static_cast<float>(c.detector.adc_gain_dn_per_e * e.at(x, y) + c.detector.adc_offset_dn);
    return f;
  }
  render::NoiseOptions o;
  o.fixed_patterns = false;
  o.cosmic_rays = false;
  const render::DigitalImage dn = render::SensorNoise(c).apply(e, *seed, o);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) f.img.at<float>(y, x) = dn.at(x, y);
  return f;
}

CentroidOptions options_for(const SensorConfig& c) {
  CentroidOptions o;
  o.psf_sigma_px = c.optics.psf_sigma_px;
  o.gain_dn_per_e = c.detector.adc_gain_dn_per_e;
  return o;
}

TEST(GaussFit, RecoversNoiseFreeStarsTo1e4Px) {
  for (double sigma : {0.5, 0.8, 1.0}) {
    const SensorConfig c = small_sensor(sigma);
    const Field f = noise_free_field(c, grid_spots(5000.0, 41));
    const BackgroundMap bg = estimate_background(f.img);
    for (const char* name : {"gauss", "gauss_plane", "gauss_glow", "gauss_free"}) {
      const auto fit = make_centroider(name, options_for(c));
      double worst = 0.0;
      for (const auto& s : f.truth) {
        const CentroidResult r =
            fit->measure(f.img, bg, static_cast<int>(std::lround(s.x_px)), static_cast<int>(std::lround(s.y_px)));
        ASSERT_TRUE(r.ok);
        worst = std::max({worst, std::abs(r.x - s.x_px), std::abs(r.y - s.y_px)});
      }
      EXPECT_LT(worst, 1e-4) << name << " sigma " << sigma;
    }
  }
}

TEST(CenterOfGravity, SCurveMatchesTheAnalyticSeries) {
  // Infinite-window CoG of a pixel-integrated Gaussian: bias(x0) = sum_k (-1)^k/(pi k) exp(-2 pi^2 sigma^2 k^2)
  // sin(2 pi k x0) (models.md section 7). A 15 px window is infinite for sigma 0.3-0.4.
  for (double sigma : {0.3, 0.4}) {
    SensorConfig c = small_sensor(sigma);
    std::vector<render::StarSpot> spots;
    for (int k = 0; k < 21; ++k) spots.push_back({40.0 + 20.0 * k + (k / 20.0 - 0.5), 100.0, 5000.0});
    const Field f = noise_free_field(c, spots);
    const BackgroundMap bg = estimate_background(f.img);
    CentroidOptions o = options_for(c);
    o.window_px = 15;
    const auto cog = make_centroider("cog", o);
    for (const auto& s : spots) {
      const double x0 = s.x_px - std::round(s.x_px);
      double series = 0.0;
      for (int k = 1; k <= 10; ++k) {
        series += std::pow(-1.0, k) / (std::numbers::pi * k) *
                  std::exp(-2.0 * std::pow(std::numbers::pi * sigma * k, 2)) *
                  std::sin(2.0 * std::numbers::pi * k * x0);
      }
      const CentroidResult r = cog->measure(f.img, bg, static_cast<int>(std::lround(s.x_px)), 100);
      ASSERT_TRUE(r.ok);
      EXPECT_NEAR(r.x - s.x_px, series, 2e-5) << "sigma " << sigma << " phase " << x0;
    }
  }
}

// Monte Carlo of the Gaussian fit against the CRLB for the image's noise (dark + read + quantisation).
double fit_error_over_crlb(double sigma, double snr, int images) {
  const SensorConfig c = small_sensor(sigma);
  CrlbInput in;
  in.psf_sigma_px = sigma;
  in.background_e = c.detector.dark_current_e_s * c.detector.exposure_s;
  const double K = c.detector.adc_gain_dn_per_e;
  // Quantisation adds 1/12 DN^2 = 1/(12 K^2) e^2 of variance per pixel: part of the image's noise floor.
  in.read_noise_e = std::sqrt(c.detector.read_noise_e * c.detector.read_noise_e + 1.0 / (12.0 * K * K));
  in.flux_e = flux_for_snr(snr, in);
  const auto fit = make_centroider("gauss", options_for(c));
  double sum2 = 0.0;
  int n = 0;
  for (int im = 0; im < images; ++im) {
    const Field f = noisy_field(c, grid_spots(in.flux_e, 100 + im), 200 + im);
    const BackgroundMap bg = estimate_background(f.img);
    for (const auto& s : f.truth) {
      const CentroidResult r =
          fit->measure(f.img, bg, static_cast<int>(std::lround(s.x_px)), static_cast<int>(std::lround(s.y_px)));
      if (!r.ok) continue;
      sum2 += std::pow(r.x - s.x_px, 2) + std::pow(r.y - s.y_px, 2);
      n += 2;
    }
  }
  return std::sqrt(sum2 / n) / crlb_x_phase_averaged(in);
}

TEST(GaussFit, SitsAtTheCramerRaoBound) {
  // 5 images x 400 stars: the ratio's statistical error is ~1.1 %.
  for (double snr : {10.0, 50.0, 200.0}) {
    const double ratio = fit_error_over_crlb(0.8, snr, 5);
    EXPECT_GE(ratio, 0.9) << "snr " << snr;
    EXPECT_LE(ratio, 1.1) << "snr " << snr;
    RecordProperty("ratio_snr_" + std::to_string(static_cast<int>(snr)), std::to_string(ratio));
  }
  const double narrow = fit_error_over_crlb(0.5, 30.0, 5);
  EXPECT_GE(narrow, 0.9);
  EXPECT_LE(narrow, 1.1);
}

// The fit's weights follow its own model (1/(rms^2 + gain * star)), so its estimate is defined by the score
// J^T W r = 0 with W the solution's weights (the Poisson ML equations), not by the smallest chi^2 over points with
// their own weights. At each returned solution, the model's pixels from core/psf, its Jacobian by central
// differences, and one Gauss-Newton step from there must stay below the fit's 1e-6 px stopping step.
TEST(GaussFit, EndsAtTheRootOfItsWeightedScore) {
  const SensorConfig c = small_sensor(0.8);
  const CentroidOptions o = options_for(c);
  const auto fit = make_centroider("gauss_level", o);
  double worst = 0.0;
  int n = 0;
  for (const double flux_e : {1500.0, 6000.0}) {
    const Field f = noisy_field(c, grid_spots(flux_e, 61), 62);
    const BackgroundMap bg = estimate_background(f.img);
    for (const auto& s : f.truth) {
      const int x0 = static_cast<int>(std::lround(s.x_px)), y0 = static_cast<int>(std::lround(s.y_px));
      const CentroidResult r = fit->measure(f.img, bg, x0, y0);
      ASSERT_TRUE(r.ok);
      // The fit's window: 7 x 7 around the brightest pixel within +-1 px, the noise read from the map there.
      int cx = x0, cy = y0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (f.img.at<float>(y0 + dy, x0 + dx) > f.img.at<float>(cy, cx)) cx = x0 + dx, cy = y0 + dy;
      const double rms = bg.rms(cx, cy);
      const Eigen::Vector4d p(r.x, r.y, r.flux_dn, r.background_dn);
      const auto star = [&](const Eigen::Vector4d& q, int x, int y) {
        return q(2) * psf_pixel_fraction(x - q(0), o.psf_sigma_px) * psf_pixel_fraction(y - q(1), o.psf_sigma_px);
      };
      Eigen::Matrix4d fisher = Eigen::Matrix4d::Zero();
      Eigen::Vector4d score = Eigen::Vector4d::Zero();
      for (int y = cy - 3; y <= cy + 3; ++y)
        for (int x = cx - 3; x <= cx + 3; ++x) {
          const double m = star(p, x, y);
          const double wt = 1.0 / (rms * rms + o.gain_dn_per_e * std::max(0.0, m));
          Eigen::Vector4d J;
          for (int k = 0; k < 4; ++k) {
            const double h = k < 2 ? 1e-5 : 1e-5 * std::max(1.0, std::abs(p(k)));
            Eigen::Vector4d a = p, b = p;
            a(k) += h;
            b(k) -= h;
            J(k) = (star(a, x, y) + a(3) - star(b, x, y) - b(3)) / (2.0 * h);
          }
          fisher += wt * J * J.transpose();
          score += wt * (f.img.at<float>(y, x) - m - p(3)) * J;
        }
      const Eigen::Vector4d step = solve_symmetric(fisher, score);
      worst = std::max({worst, std::abs(step(0)), std::abs(step(1))});
      ++n;
    }
  }
  EXPECT_GT(n, 700);
  EXPECT_LT(worst, 3e-6);
  RecordProperty("worst_step_micro_px", std::to_string(worst * 1e6));
}

TEST(Centroiders, ReportedCovarianceMatchesScatter) {
  // The Gaussian fit's inverse-Fisher covariance is what attitude determination will weight by.
  const SensorConfig c = small_sensor(0.8);
  constexpr int kFields = 6;  // 4800 samples: the mean's statistical error ~0.02 (one field's 800: ~0.05)
  std::vector<Field> fields;
  for (int k = 0; k < kFields; ++k) fields.push_back(noisy_field(c, grid_spots(3000.0, 51 + 2 * k), 52 + 2 * k));
  for (const char* name : {"gauss", "cog5", "iwc"}) {
    const auto m = make_centroider(name, options_for(c));
    double z2 = 0.0;
    int n = 0;
    for (const Field& f : fields) {
      const BackgroundMap bg = estimate_background(f.img);
      for (const auto& s : f.truth) {
        const CentroidResult r =
            m->measure(f.img, bg, static_cast<int>(std::lround(s.x_px)), static_cast<int>(std::lround(s.y_px)));
        ASSERT_TRUE(r.ok) << name;
        z2 += std::pow(r.x - s.x_px, 2) / r.cov(0, 0) + std::pow(r.y - s.y_px, 2) / r.cov(1, 1);
        n += 2;
      }
    }
    // Mean normalised squared error ~1 for the fit. The CoG S-curve adds to cog5, and IWC keeps a little of its
    // own: over 30 fields 0.99-1.01 / 1.11-1.15 / 1.14-1.15 (gauss / cog5 / iwc, two noise streams; iwc was 1.26
    // with ERRX2WIN's D = sum w I / 2).
    const std::string id(name);
    EXPECT_NEAR(z2 / n, 1.0, id == "gauss" ? 0.1 : id == "cog5" ? 0.25 : 0.2) << name;
    RecordProperty("z2_" + id, std::to_string(z2 / n));
  }
}

TEST(GaussFit, PhotonTransferOnTheStarsMeasuresTheGain) {
  // Stars fitted with weights from an assumed gain: their pixel residuals, corrected for each pixel's leverage,
  // grow as gain * signal. Starting from no shot noise at all, the estimate fed back into the weights converges on
  // the detector's gain (the leverage correction is exact once the weights are right).
  for (double gain : {0.3, 1.2}) {
    SensorConfig c = small_sensor(0.9);
    c.detector.adc_gain_dn_per_e = gain;
    c.detector.full_well_e = 1e6;
    c.detector.adc_bits = 16;
    for (const char* name : {"gauss", "gauss_free"}) {
      double sum = 0.0;
      constexpr int kFields = 16;
      for (int field = 0; field < kFields; ++field) {
        const Field f = noisy_field(c, grid_spots(20000.0, 43), 9 + static_cast<std::uint64_t>(field));
        const BackgroundMap bg = estimate_background(f.img);
        CentroidOptions o = options_for(c);
        o.gain_dn_per_e = 0.0;
        o.photon_transfer = true;
        for (int pass = 0; pass < 3; ++pass) {
          const auto fit = make_centroider(name, o);
          std::vector<std::array<double, 2>> sums;
          for (const auto& s : f.truth) {
            const CentroidResult r =
                fit->measure(f.img, bg, static_cast<int>(std::lround(s.x_px)), static_cast<int>(std::lround(s.y_px)));
            ASSERT_TRUE(r.ok);
            sums.push_back({r.excess_var_dot_model, r.model_squared});
          }
          o.gain_dn_per_e = pooled_gain(sums);
        }
        // 400 stars of ~50 pixels: one field's estimate scatters by 3.3 % about a mean 2-3.5 % low (fields 9-24:
        // 0.894-1.034 of the gain with the counter-based noise streams, 0.907-1.056 with the earlier ones; the
        // first pass, with no shot noise in the weights, 12-15 % low, the second within 0.2 % of the last).
        EXPECT_NEAR(o.gain_dn_per_e, gain, 0.12 * gain) << name << " gain " << gain << " field " << field;
        sum += o.gain_dn_per_e;
      }
      // Sixteen fields resolve the mean to 0.8 %: 0.965 of the gain (0.979 with the earlier noise streams, whose four
      // fields 9-12 had read 0.99-1.00). The estimator reads a few per cent low, its cause not yet found; it grows
      // with the background's noise (0.988 without dark charge and read noise, 0.969 without read noise). The mean
      // is held within 5 %, and 10 % low would fail.
      EXPECT_NEAR(sum / kFields, gain, 0.05 * gain) << name << " gain " << gain;
    }
  }
}

TEST(GaussFit, PooledGainLeavesOutWildStars) {
  std::vector<std::array<double, 2>> sums(20, {3.0, 10.0});  // 0.3 each
  sums.push_back({500.0, 10.0});                             // a blend: 50
  EXPECT_NEAR(pooled_gain(sums), 0.3, 1e-12);
  EXPECT_EQ(pooled_gain({}), 0.0);
  EXPECT_EQ(pooled_gain({{-1.0, 10.0}}), 0.0);  // no excess at all: no shot noise measured
}

// Mean error along y over sigma_y, share of stars with a plane, and the error's scatter over the reported sigma.
struct SlopeScore {
  double mean_z_y = 0.0, plane_share = 0.0, rms_z = 0.0;
  int n = 0;
};
SlopeScore score_on(const Centroider& fit, const std::vector<Field>& fields) {
  SlopeScore s;
  double sz = 0.0, sz2 = 0.0;
  for (const Field& f : fields) {
    const BackgroundMap bg = estimate_background(f.img);
    for (const auto& t : f.truth) {
      const CentroidResult r =
          fit.measure(f.img, bg, static_cast<int>(std::lround(t.x_px)), static_cast<int>(std::lround(t.y_px)));
      if (!r.ok) continue;
      const double zx = (r.x - t.x_px) / std::sqrt(r.cov(0, 0)), zy = (r.y - t.y_px) / std::sqrt(r.cov(1, 1));
      sz += zy;
      sz2 += zx * zx + zy * zy;
      s.plane_share += r.fitted_plane;
      ++s.n;
    }
  }
  s.mean_z_y = sz / s.n;
  s.plane_share /= s.n;
  s.rms_z = std::sqrt(sz2 / (2.0 * s.n));
  return s;
}

TEST(GaussFit, BackgroundPlaneRemovesTheSlopeBias) {
  // A background rising 0.4 e- per pixel along y (the limb glow 20-30 km above the Earth: ~8 e- falling off over
  // ~20 px) under 2000 e- stars. A level under the star leaves the slope's odd part to the position: the fit is
  // pulled up the slope. The reference is the same fit on the noise-free image, whose error is that bias alone
  // (weighted as the noisy fits are: with the noisy image's background rms).
  const SensorConfig c = small_sensor(0.8);
  constexpr double kGradient = 0.4, kFlux = 2000.0;
  std::vector<Field> noisy;
  for (int k = 0; k < 3; ++k) noisy.push_back(sloped_field(c, grid_spots(kFlux, 62 + k), kGradient, 70 + k));
  const Field clean = sloped_field(c, grid_spots(kFlux, 61), kGradient, std::nullopt);
  const BackgroundMap clean_bg = estimate_background(noisy[0].img);

  const auto level = make_centroider("gauss_level", options_for(c));
  double clean_bias = 0.0;
  for (const auto& t : clean.truth)
    clean_bias += (level
                       ->measure(clean.img, clean_bg, static_cast<int>(std::lround(t.x_px)),
                                 static_cast<int>(std::lround(t.y_px)))
                       .y -
                   t.y_px) /
                  clean.truth.size();
  EXPECT_GT(clean_bias, 0.002);  // up the slope: 0.0037 px, ~0.1 sigma
  const SlopeScore lv = score_on(*level, noisy);
  // 1200 stars: the mean of z is known to +-0.03; the noisy fits carry the noise-free bias.
  double sigma_y = 0.0;
  for (const auto& t : noisy[0].truth) {
    const CentroidResult r =
        level->measure(noisy[0].img, estimate_background(noisy[0].img), static_cast<int>(std::lround(t.x_px)),
                       static_cast<int>(std::lround(t.y_px)));
    sigma_y += std::sqrt(r.cov(1, 1)) / noisy[0].truth.size();
  }
  EXPECT_NEAR(lv.mean_z_y, clean_bias / sigma_y, 0.1);
  EXPECT_GT(lv.mean_z_y, 0.1);
  EXPECT_DOUBLE_EQ(lv.plane_share, 0.0);

  // The plane fit: no bias (noise-free to 1e-4 px, noisy within the mean's +-3 sigma) and its covariance honest.
  const auto plane = make_centroider("gauss_plane", options_for(c));
  for (const auto& t : clean.truth) {
    const CentroidResult r = plane->measure(clean.img, clean_bg, static_cast<int>(std::lround(t.x_px)),
                                            static_cast<int>(std::lround(t.y_px)));
    ASSERT_TRUE(r.ok);
    EXPECT_NEAR(r.y, t.y_px, 1e-4);
    EXPECT_NEAR(r.x, t.x_px, 1e-4);
  }
  const SlopeScore pl = score_on(*plane, noisy);
  EXPECT_NEAR(pl.mean_z_y, 0.0, 0.09);
  EXPECT_NEAR(pl.rms_z, 1.0, 0.06);
  EXPECT_DOUBLE_EQ(pl.plane_share, 1.0);

  // gauss: the background map sees the slope, so every star gets the glow model (the plane and a curvature, here
  // none); on a flat sky none does.
  const auto glow = make_centroider("gauss_glow", options_for(c));
  const SlopeScore gl = score_on(*glow, noisy);
  EXPECT_NEAR(gl.mean_z_y, 0.0, 0.09);
  EXPECT_NEAR(gl.rms_z, 1.0, 0.06);
  EXPECT_NEAR(gl.mean_z_y, pl.mean_z_y, 0.03);  // the same stars: the two fits differ by the curvature's noise
  const auto autof = make_centroider("gauss", options_for(c));
  const SlopeScore au = score_on(*autof, noisy);
  EXPECT_EQ(au.plane_share, 1.0);
  EXPECT_DOUBLE_EQ(au.mean_z_y, gl.mean_z_y);  // the same fit from the same start
  const SlopeScore flat = score_on(*autof, {noisy_field(c, grid_spots(kFlux, 66), 76)});
  EXPECT_LE(flat.plane_share, 0.02);
}

TEST(GaussFit, TheGlowModelTakesTheBackgroundsCurvature) {
  // A background curving along y as the limb glow does: 0.6 e-/px^2 (the glow's 60 e- over its 10 px scale
  // squared; e-folding over 10 px is ~20 km up on the low-noise sensor), its slope growing away from the middle
  // row. Noise-free, so the fits' errors are the model's alone (weighted as noisy fits are: with the noisy image's
  // map, whose rms is the noise's; the noise-free map's would leave the star's pixels no weight beside the sky's).
  // Under a plane the curvature, even about the window's centre pixel, is odd about a star off it: a y error set
  // by the star's sub-pixel phase. The glow model holds the curvature: exact for this background, as the level is
  // for a flat one.
  const SensorConfig c = small_sensor(0.8);
  constexpr double kCurvature = 0.6, kFlux = 2000.0;
  const std::vector<render::StarSpot> spots = grid_spots(kFlux, 91);
  const Field f = sloped_field(c, spots, 0.0, std::nullopt, kCurvature);
  const BackgroundMap bg = estimate_background(sloped_field(c, spots, 0.0, 92, kCurvature).img);
  // The stars within 120 rows of the middle: a background up to 4300 e- there, the image's top rows saturate.
  std::vector<render::StarSpot> stars;
  for (const auto& t : f.truth)
    if (std::abs(t.y_px - kSize / 2) <= 120) stars.push_back(t);
  auto errors_y = [&](const char* name) {
    const auto fit = make_centroider(name, options_for(c));
    std::vector<double> dy;
    for (const auto& t : stars) {
      const CentroidResult r =
          fit->measure(f.img, bg, static_cast<int>(std::lround(t.x_px)), static_cast<int>(std::lround(t.y_px)));
      EXPECT_TRUE(r.ok) << name;
      dy.push_back(r.y - t.y_px);
      // x is even in a curvature along y; the plane's x moves by ~1e-4 px through the weights, which follow the
      // star.
      if (std::string(name) == "gauss_glow") {
        EXPECT_NEAR(r.x, t.x_px, 1e-4);
      }
    }
    return dy;
  };
  const std::vector<double> glow = errors_y("gauss_glow"), plane = errors_y("gauss_plane");
  double worst_glow = 0.0, plane_low = 0.0, plane_high = 0.0;
  int low = 0, high = 0;
  for (std::size_t k = 0; k < stars.size(); ++k) {
    worst_glow = std::max(worst_glow, std::abs(glow[k]));
    // The plane's error by the star's side of its window's centre pixel.
    const double phase = stars[k].y_px - std::round(stars[k].y_px);
    if (phase < -0.2) plane_low += plane[k], ++low;
    if (phase > 0.2) plane_high += plane[k], ++high;
  }
  EXPECT_LT(worst_glow, 1e-4);
  ASSERT_GT(low, 20);
  ASSERT_GT(high, 20);
  // A star below its window's centre pixel is moved down, one above it up (the curvature's odd part about the
  // star): ~3e-4 px each way, ~0.01 of these stars' position sigma, the same in every frame at that phase.
  EXPECT_LT(plane_low / low, -2e-4);
  EXPECT_GT(plane_high / high, 2e-4);
}

TEST(GaussFit, StartsFromTheRingOfItsWindow) {
  // The start's level comes from the ring of the window's nominal border, robust to what may lie on it: a star at
  // the image's edge (its centre a quarter pixel beyond it: the window is clipped, and the image's edge column is its
  // core, not the window's border), and a star 2.4 px off the window's centre (the search from a detection 3 px
  // away), whose bright row lies on the ring. The fits find them, noise-free to 1e-4 px (weighted with the noisy
  // image's map).
  const SensorConfig c = small_sensor(0.8);
  const std::vector<render::StarSpot> spots{{-0.25, 100.2, 3000.0}, {200.4, 203.4, 3000.0}, {300.2, 300.4, 3000.0}};
  const Field f = noise_free_field(c, spots);
  const BackgroundMap bg = estimate_background(noisy_field(c, spots, 93).img);
  for (const char* name : {"gauss_level", "gauss_plane", "gauss_glow"}) {
    const auto fit = make_centroider(name, options_for(c));
    const CentroidResult edge = fit->measure(f.img, bg, 0, 100);
    ASSERT_TRUE(edge.ok) << name;
    EXPECT_NEAR(edge.x, -0.25, 1e-4) << name;
    EXPECT_NEAR(edge.y, 100.2, 1e-4) << name;
    const CentroidResult off = fit->measure(f.img, bg, 200, 200);  // the window about (200, 201)
    ASSERT_TRUE(off.ok) << name;
    EXPECT_NEAR(off.x, 200.4, 1e-4) << name;
    EXPECT_NEAR(off.y, 203.4, 1e-4) << name;
    const CentroidResult centred = fit->measure(f.img, bg, 300, 300);
    ASSERT_TRUE(centred.ok) << name;
    EXPECT_NEAR(centred.y, 300.4, 1e-4) << name;
  }
}

TEST(Saturation, ReadFromTheImage) {
  cv::Mat img(64, 64, CV_32F, cv::Scalar(100.0f));
  img.at<float>(10, 10) = 3000.0f;  // one unsaturated peak
  EXPECT_TRUE(std::isinf(plateau_saturation_dn(img)));
  img.at<float>(10, 11) = 3000.0f;  // a flat top
  EXPECT_EQ(plateau_saturation_dn(img), 3000.0);
  img.at<float>(30, 30) = 4095.0f;  // one pixel at a 12-bit ADC's top code
  EXPECT_EQ(plateau_saturation_dn(img), 4095.0);
}

TEST(Centroiders, UnknownNameIsRejected) {
  EXPECT_THROW(make_centroider("magic", CentroidOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace starfix::starid
