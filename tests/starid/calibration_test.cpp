// Dark and flat-field calibration against the detector model's own fixed patterns, and its purpose: centroids of
// stars that stay on the same pixels lose the error the patterns had made common to all their frames.
#include "starfix/starid/calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "starfix/render/noise.hpp"
#include "starfix/render/rasterizer.hpp"
#include "starfix/starid/background.hpp"
#include "starfix/starid/centroid.hpp"

namespace starfix::starid {
namespace {

constexpr int kSize = 256;

SensorConfig small_sensor() {
  SensorConfig c;
  c.camera.width_px = c.camera.height_px = kSize;
  c.detector.cosmic_ray_rate_cm2_s = 0.0;
  return c;
}

cv::Mat frame(const render::SensorNoise& noise, const render::ElectronImage& e, std::uint64_t seed) {
  render::NoiseOptions o;
  o.cosmic_rays = false;
  const render::DigitalImage d = noise.apply(e, seed, o);
  cv::Mat m(kSize, kSize, CV_32F);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) m.at<float>(y, x) = d.at(x, y);
  return m;
}

render::ElectronImage uniform(float e) {
  render::ElectronImage img;
  img.width = img.height = kSize;
  img.e.assign(static_cast<std::size_t>(kSize) * kSize, e);
  return img;
}

DetectorCalibration calibrate(const SensorConfig& c, const render::SensorNoise& noise, int darks, int flats) {
  CalibrationBuilder b;
  for (int k = 0; k < darks; ++k) b.add_dark(frame(noise, uniform(0.0f), 1000 + k));
  const render::ElectronImage light = uniform(static_cast<float>(0.5 * c.detector.full_well_e));
  for (int k = 0; k < flats; ++k) b.add_flat(frame(noise, light, 5000 + k));
  return b.finish();
}

double rms(const cv::Mat& m) {
  return std::sqrt(cv::mean(m.mul(m))[0]);
}

TEST(Calibration, MapsRecoverTheSensorsFixedPatternsWithinTheirReportedErrors) {
  const SensorConfig c = small_sensor();
  const render::SensorNoise noise(c);
  const DetectorCalibration cal = calibrate(c, noise, 256, 32);
  const double K = c.detector.adc_gain_dn_per_e;
  // The truth: expected dark DN = K (mu_dark + DSNU [+ hot]) + offset; gain = (1 + PRNU) over its mean.
  cv::Mat dark_true(kSize, kSize, CV_32F), gain_true(kSize, kSize, CV_32F);
  std::vector<float> hot(static_cast<std::size_t>(kSize) * kSize, 0.0f);
  for (const auto& h : noise.hot_pixels()) hot[static_cast<std::size_t>(h.index)] = h.dark_e;
  for (int k = 0; k < kSize * kSize; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const double dark_e = hot[i] > 0.0f ? hot[i] : noise.dark_mean_e();
    dark_true.at<float>(k) = static_cast<float>(K * (dark_e + noise.dsnu_e()[i]) + c.detector.adc_offset_dn);
    gain_true.at<float>(k) = noise.prnu_gain()[i];
  }
  gain_true /= cv::mean(gain_true)[0];
  const double dark_err = rms(cal.dark_dn - dark_true), gain_err = rms(cal.gain - gain_true);
  // Before calibration the patterns are K * DSNU (0.9 DN) and PRNU (1 %); after, what 256 darks (4 DN / 16) and
  // 32 flats leave.
  EXPECT_LT(dark_err, 0.35 * K * c.detector.dsnu_e);
  EXPECT_LT(gain_err, 0.3 * c.detector.prnu);
  EXPECT_NEAR(dark_err / cal.dark_error_dn, 1.0, 0.15);
  EXPECT_NEAR(gain_err / cal.gain_error, 1.0, 0.15);
  EXPECT_EQ(cal.dark_frames, 256);
  EXPECT_EQ(cal.flat_frames, 32);
}

TEST(Calibration, CorrectedStarsLoseTheErrorCommonToTheirFrames) {
  // 64 bright stars (20,000 e-) on fixed pixels, 16 frames each: the mean centroid error of a star over its frames
  // is the fixed patterns' bias plus the temporal error / 4. The test compares that mean with the temporal level.
  SensorConfig c = small_sensor();
  c.detector.prnu = 0.02;  // twice the default, to make the effect plain
  const render::SensorNoise noise(c);
  const DetectorCalibration cal = calibrate(c, noise, 64, 64);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> frac(-0.5, 0.5);
  std::vector<render::StarSpot> spots;
  for (int gy = 1; gy <= 8; ++gy)
    for (int gx = 1; gx <= 8; ++gx) spots.push_back({gx * 28.0 + frac(rng), gy * 28.0 + frac(rng), 20000.0});
  const auto raster = render::make_cpu_rasterizer(kSize, kSize, c.optics.psf_sigma_px);
  const render::ElectronImage sky = raster->draw(spots);
  CentroidOptions co;
  co.psf_sigma_px = c.optics.psf_sigma_px;
  co.gain_dn_per_e = c.detector.adc_gain_dn_per_e;
  const auto fit = make_centroider("gauss", co);
  constexpr int kFrames = 16;
  auto mean_errors = [&](bool calibrated, double& temporal_rms) {
    std::vector<Eigen::Vector2d> sum(spots.size(), Eigen::Vector2d::Zero());
    double sum2 = 0.0;
    std::vector<std::vector<Eigen::Vector2d>> all(spots.size());
    for (int f = 0; f < kFrames; ++f) {
      cv::Mat img = frame(noise, sky, 100 + f);
      if (calibrated) apply_calibration(cal, img, img);
      const BackgroundMap bg = estimate_background(img);
      for (std::size_t s = 0; s < spots.size(); ++s) {
        const CentroidResult r = fit->measure(img, bg, static_cast<int>(std::lround(spots[s].x_px)),
                                              static_cast<int>(std::lround(spots[s].y_px)));
        EXPECT_TRUE(r.ok);
        const Eigen::Vector2d e(r.x - spots[s].x_px, r.y - spots[s].y_px);
        sum[s] += e;
        all[s].push_back(e);
      }
    }
    double mean2 = 0.0;
    for (std::size_t s = 0; s < spots.size(); ++s) {
      const Eigen::Vector2d m = sum[s] / kFrames;
      mean2 += m.squaredNorm();
      for (const auto& e : all[s]) sum2 += (e - m).squaredNorm();
    }
    temporal_rms = std::sqrt(sum2 / (spots.size() * (kFrames - 1.0)));
    return std::sqrt(mean2 / static_cast<double>(spots.size()));
  };
  double temporal_raw = 0.0, temporal_cal = 0.0;
  const double common_raw = mean_errors(false, temporal_raw);
  const double common_cal = mean_errors(true, temporal_cal);
  // Independent frames would give means of temporal / sqrt(16) (to ~9 % with 64 stars x 2 axes).
  const double independent = temporal_cal / std::sqrt(static_cast<double>(kFrames));
  EXPECT_GT(common_raw, 2.0 * independent);
  EXPECT_LT(common_cal, 1.3 * independent);
  RecordProperty("common_raw_px", std::to_string(common_raw));
  RecordProperty("common_calibrated_px", std::to_string(common_cal));
  RecordProperty("independent_px", std::to_string(independent));
}

TEST(Calibration, FloatFramesGiveTheMapsOfTheir16BitValues) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> dn(0, 65535);
  CalibrationBuilder b16, b32;
  double dark_35 = 0.0;  // pixel (3, 5) of the darks, summed by hand
  for (int k = 0; k < 6; ++k) {
    cv::Mat f(8, 16, CV_16U);
    for (int i = 0; i < f.rows * f.cols; ++i) f.at<std::uint16_t>(i / f.cols, i % f.cols) = dn(rng);
    if (k >= 3) f += 20000;  // the flats brighter (saturating at 65535)
    if (k < 3) dark_35 += f.at<std::uint16_t>(3, 5);
    cv::Mat f32;
    f.convertTo(f32, CV_32F);
    k < 3 ? b16.add_dark(f) : b16.add_flat(f);
    k < 3 ? b32.add_dark(f32) : b32.add_flat(f32);
  }
  const DetectorCalibration a = b16.finish(), c = b32.finish();
  EXPECT_EQ(cv::norm(a.dark_dn, c.dark_dn, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.gain, c.gain, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.dark_error_dn, c.dark_error_dn);
  EXPECT_EQ(a.gain_error, c.gain_error);
  EXPECT_FLOAT_EQ(a.dark_dn.at<float>(3, 5), static_cast<float>(dark_35 / 3.0));
  EXPECT_GT(a.dark_error_dn, 100.0);  // uniform values: ~18900 DN of temporal spread over sqrt(3)
}

TEST(Calibration, BadInputsAreRejected) {
  CalibrationBuilder b;
  b.add_dark(cv::Mat(4, 4, CV_16U, cv::Scalar(100)));
  EXPECT_THROW(b.add_dark(cv::Mat(4, 5, CV_16U, cv::Scalar(100))), std::invalid_argument);
  b.add_dark(cv::Mat(4, 4, CV_16U, cv::Scalar(101)));
  EXPECT_THROW(b.add_dark(cv::Mat(4, 4, CV_8U, cv::Scalar(100))), std::invalid_argument);  // neither 16-bit nor float
  EXPECT_THROW(b.finish(), std::invalid_argument);                                         // no flats
  b.add_flat(cv::Mat(4, 4, CV_16U, cv::Scalar(90)));
  b.add_flat(cv::Mat(4, 4, CV_16U, cv::Scalar(90)));
  EXPECT_THROW(b.finish(), std::invalid_argument);  // flats no brighter than darks
  CalibrationBuilder ok;
  for (int k = 0; k < 2; ++k) ok.add_dark(cv::Mat(4, 4, CV_16U, cv::Scalar(100 + k)));
  for (int k = 0; k < 2; ++k) ok.add_flat(cv::Mat(4, 4, CV_16U, cv::Scalar(2000 + k)));
  const DetectorCalibration cal = ok.finish();
  cv::Mat out;
  EXPECT_THROW(apply_calibration(cal, cv::Mat(5, 4, CV_32F, cv::Scalar(0)), out), std::invalid_argument);
  apply_calibration(cal, cv::Mat(4, 4, CV_16U, cv::Scalar(1100)), out);
  // (1100 - 100.5) / 1 + 100.5
  EXPECT_NEAR(out.at<float>(2, 2), 1100.0f, 1e-3f);
}

}  // namespace
}  // namespace starfix::starid
