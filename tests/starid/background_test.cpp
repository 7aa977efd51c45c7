// The background and noise maps, and the extraction next to a sharp bright edge (the Earth's disk in a limb frame).
#include "starfix/starid/background.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <random>

#include "median9.hpp"
#include "starfix/core/psf.hpp"
#include "starfix/starid/extract.hpp"
#include "starfix/starid/image_file.hpp"

namespace starfix::starid {
namespace {

constexpr int kSize = 256;
constexpr double kSky = 100.0, kNoise = 5.0, kDisk = 200.0;  // DN: level, pixel noise, disk above the sky
constexpr int kEdgeRow = 150;                                // rows >= this are the disk (inside a 32 px mesh: 128-160)

// Sky with white Gaussian noise; rows from kEdgeRow on hold a flat bright disk (a limb edge along the rows).
cv::Mat sky(bool with_disk, unsigned seed) {
  cv::Mat img(kSize, kSize, CV_32F);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.0f, static_cast<float>(kNoise));
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      img.at<float>(y, x) = static_cast<float>(kSky + (with_disk && y >= kEdgeRow ? kDisk : 0.0)) + n(rng);
  return img;
}

void add_star(cv::Mat& img, double x0, double y0, double flux_dn, double sigma_px) {
  for (int y = static_cast<int>(y0) - 6; y <= static_cast<int>(y0) + 6; ++y)
    for (int x = static_cast<int>(x0) - 6; x <= static_cast<int>(x0) + 6; ++x)
      img.at<float>(y, x) +=
          static_cast<float>(flux_dn * psf_pixel_fraction(x - x0, sigma_px) * psf_pixel_fraction(y - y0, sigma_px));
}

// The mesh's 3 x 3 median by the network is nth_element's median: continuous values, and values from a handful of
// levels (ties everywhere, as in flat meshes filled from their neighbours); a wrong or missing exchange fails it.
TEST(Background, MedianOfNineIsTheSelectedMedian) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(100.0, 5.0);
  std::uniform_int_distribution<int> level(0, 3);
  for (int trial = 0; trial < 200000; ++trial) {
    std::array<double, 9> v;
    for (double& x : v) x = trial % 2 ? normal(rng) : static_cast<double>(level(rng));
    std::array<double, 9> sorted = v;
    std::nth_element(sorted.begin(), sorted.begin() + 4, sorted.end());
    ASSERT_EQ(detail::median_of_9(v), sorted[4]) << "trial " << trial;
  }
}

TEST(Background, FlatSkyLevelAndNoise) {
  const BackgroundMap bg = estimate_background(sky(false, 1));
  double worst_level = 0.0, worst_rms = 0.0, sum_rms = 0.0;
  int n = 0;
  for (int y = 8; y < kSize; y += 16)
    for (int x = 8; x < kSize; x += 16, ++n) {
      worst_level = std::max(worst_level, std::abs(bg.level(x, y) - kSky));
      worst_rms = std::max(worst_rms, std::abs(bg.rms(x, y) / kNoise - 1.0));
      sum_rms += bg.rms(x, y) / kNoise;
    }
  // ~120 values and ~230 differences per mesh, then a 3x3 median: the level to ~0.3 DN, the rms to ~3 % each
  // (the 3 sigma clipping of a normal distribution takes 1.3 % off its spread).
  EXPECT_LT(worst_level, 1.0);
  EXPECT_LT(worst_rms, 0.10);
  EXPECT_NEAR(sum_rms / n, 1.0, 0.025);
}

TEST(Background, APixelReadAloneIsItsRowsValue) {
  // Meshes of random levels over an image whose size is no multiple of the mesh (uneven column runs): the passes
  // that read rows and the code that reads single pixels must see the same map, bit for bit.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(50.0, 150.0);
  cv::Mat level(7, 9, CV_64F), rms(7, 9, CV_64F);
  for (int r = 0; r < 7; ++r)
    for (int c = 0; c < 9; ++c) level.at<double>(r, c) = u(rng), rms.at<double>(r, c) = 0.05 * u(rng);
  const int width = 9 * 29 + 5, height = 7 * 29 + 3;
  const BackgroundMap bg(level, rms, width, height, 29);
  std::vector<float> lrow(width), rrow(width);
  int differ = 0;
  double worst = 0.0;
  for (int y = 0; y < height; ++y) {
    bg.level_row(y, lrow.data());
    bg.rms_row(y, rrow.data());
    for (int x = 0; x < width; ++x) {
      differ += bg.level_at(x, y) != lrow[x] || bg.rms_at(x, y) != rrow[x];
      // And both are the bilinear map (in float).
      worst = std::max(worst, std::abs(lrow[x] - bg.level(x, y)) / bg.level(x, y));
    }
  }
  EXPECT_EQ(differ, 0);
  EXPECT_LT(worst, 1e-6);
}

TEST(Background, AnIgnoredRegionIsTheSameAsMissingPixels) {
  // The mask's pixels count as if they were not there: the same maps as the image with them set to NaN, bit for bit
  // (the meshes wholly inside the mask, partly inside, and clear of it all take their own paths).
  cv::Mat img = sky(true, 9);
  cv::Mat ignore(kSize / 4, kSize / 4, CV_8U, cv::Scalar(0));  // binned by 4
  ignore.rowRange(kEdgeRow / 4 - 2, kSize / 4).setTo(1);       // the disk and 8 px above it
  ignore(cv::Rect(10, 5, 3, 7)).setTo(1);                      // and a patch inside one mesh of the sky
  cv::Mat missing = img.clone();
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      if (ignore.at<std::uint8_t>(y / 4, x / 4)) missing.at<float>(y, x) = NAN;
  const BackgroundMap masked = estimate_background(img, ignore, 2), nan = estimate_background(missing);
  for (const auto& [a, b] : {std::pair{masked.level_mesh(), nan.level_mesh()}, {masked.rms_mesh(), nan.rms_mesh()}})
    for (int r = 0; r < a.rows; ++r)
      for (int c = 0; c < a.cols; ++c) EXPECT_EQ(a.at<double>(r, c), b.at<double>(r, c)) << "mesh " << r << ", " << c;
  // And the disk's meshes are filled from the sky's: the disk's 200 DN are not in the map.
  EXPECT_NEAR(masked.level(128, 240), kSky, 1.0);
}

TEST(Background, SmoothedImageNoiseIsItsPixelRms) {
  // White noise of 10 DN smoothed by the binomial (a Bayer luminance): its pixel rms is 3.75 DN, which the
  // Laplacian alone underestimates; with binomial_noise_scale the map gives the pixel rms (measured directly).
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 10.0f);
  cv::Mat white(512, 512, CV_32F);
  for (auto it = white.begin<float>(); it != white.end<float>(); ++it) *it = 100.0f + noise(rng);
  const cv::Mat smooth = luminance_from_bayer(white);
  cv::Scalar mean, stddev;
  cv::meanStdDev(smooth(cv::Rect(8, 8, 496, 496)), mean, stddev);
  EXPECT_NEAR(stddev[0], 3.75, 0.05);
  BackgroundOptions o;
  EXPECT_LT(estimate_background(smooth, o).rms(256, 256), 0.6 * stddev[0]);  // uncorrected: far too small
  o.noise_scale = binomial_noise_scale();
  // The clipped estimate keeps ~0.985 of a normal spread (docs/starid.md).
  EXPECT_NEAR(estimate_background(smooth, o).rms(256, 256) / stddev[0], 0.985, 0.03);
}

TEST(Background, NoiseOnTheLimbGlowIsThePixelNoise) {
  // A glow rising exponentially (10 px scale) to 150 DN at a line: within a mesh the values spread by the
  // gradient (~30 DN), not by noise; the noise map must stay the pixels' or faint stars there fall below the
  // threshold.
  cv::Mat img = sky(false, 2);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      img.at<float>(y, x) += static_cast<float>(150.0 * std::exp(-std::abs(y - kEdgeRow) / 10.0));
  const BackgroundMap bg = estimate_background(img);
  for (int y : {kEdgeRow - 40, kEdgeRow - 24, kEdgeRow - 8, kEdgeRow + 16})
    for (int x : {40, 128, 200}) EXPECT_NEAR(bg.rms(x, y), kNoise, 0.1 * kNoise) << "row " << y;
}

TEST(Extract, FaintStarsNextToTheDiskAreFoundAndMeasured) {
  // Stars of SNR ~12, 26-39 px above the edge: inside the band where a single background pass rejects detections,
  // and where its mesh level mixes the disk into the sky.
  ExtractOptions o;
  o.detection.psf_sigma_px = 0.8;
  o.centroid.psf_sigma_px = 0.8;
  o.centroid.gain_dn_per_e = 1.0;
  int found_masked = 0, found_single = 0, stars = 0;
  double sum_dy2 = 0.0;
  for (unsigned trial = 0; trial < 4; ++trial) {
    cv::Mat img = sky(true, 10 + trial);
    std::vector<cv::Point2d> truth;
    for (int k = 0; k < 6; ++k) {
      const cv::Point2d p(30.0 + 38.0 * k + 0.3 * trial, kEdgeRow - 26.0 - 2.4 * k + 0.17 * k * trial);
      add_star(img, p.x, p.y, 250.0, 0.8);
      truth.push_back(p);
    }
    auto count = [&](const ExtractResult& r, bool accumulate) {
      int n = 0;
      for (const auto& t : truth)
        for (const auto& s : r.stars)
          if (std::hypot(s.x - t.x, s.y - t.y) < 1.0) {
            ++n;
            if (accumulate) sum_dy2 += (s.y - t.y) * (s.y - t.y) / s.cov(1, 1);
            break;
          }
      return n;
    };
    found_masked += count(StarExtractor(o).extract(img), true);
    ExtractOptions single = o;
    single.mask_extended = false;
    found_single += count(StarExtractor(single).extract(img), false);
    stars += static_cast<int>(truth.size());
  }
  EXPECT_EQ(found_masked, stars);
  EXPECT_LE(found_single, stars - stars / 4);  // what the masking is for: a single pass loses a quarter or more
  // Measured rows agree with the truth within their covariance (24 stars: RMS of z within ~30 %).
  EXPECT_LT(std::sqrt(sum_dy2 / std::max(1, found_masked)), 1.4);
}

}  // namespace
}  // namespace starfix::starid
