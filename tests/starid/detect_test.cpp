#include "starfix/starid/detect.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <stdexcept>

#include "starfix/catalog/io.hpp"
#include "starfix/render/frame_renderer.hpp"
#include "starfix/starid/crlb.hpp"
#include "starfix/starid/extract.hpp"
#include "support/built_catalog.hpp"

namespace starfix::starid {
namespace {

class DetectionOnRenderedFrames : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    catalog_ = &test_support::built_catalog();
    index_ = &test_support::built_sky_index();
  }
  static ExtractOptions options(const SensorConfig& c) {
    ExtractOptions o;
    o.detection.psf_sigma_px = o.centroid.psf_sigma_px = c.optics.psf_sigma_px;
    o.centroid.gain_dn_per_e = c.detector.adc_gain_dn_per_e;
    o.detection.saturation_dn = std::ldexp(1.0, c.detector.adc_bits) - 1;
    return o;
  }
  static cv::Mat to_mat(const render::DigitalImage& d) {
    cv::Mat m(d.height, d.width, CV_32F);
    for (int y = 0; y < d.height; ++y)
      for (int x = 0; x < d.width; ++x) m.at<float>(y, x) = d.at(x, y);
    return m;
  }
  static const catalog::Catalog* catalog_;
  static const catalog::SkyIndex* index_;
};
const catalog::Catalog* DetectionOnRenderedFrames::catalog_ = nullptr;
const catalog::SkyIndex* DetectionOnRenderedFrames::index_ = nullptr;

TEST_F(DetectionOnRenderedFrames, CompleteAtSnr10WithFewFalseDetections) {
  SensorConfig c;
  c.detector.cosmic_ray_rate_cm2_s = 30.0;  // ~1 hit per frame, more than in orbit, to exercise the rejection
  render::FrameRenderer r(c, *index_, render::make_cpu_rasterizer(1024, 1024, 0.8));
  CrlbInput noise;
  noise.background_e = 12.5;
  int bright = 0, found_bright = 0, false_det = 0, frames = 30, hits = 0;
  std::mt19937_64 rng(61);
  std::normal_distribution<double> n01;
  for (int k = 0; k < frames; ++k) {
    render::Pose p;
    p.t = Epoch::parse_utc("2015-01-01T00:00:00");
    p.q_i_s = Quat(n01(rng), n01(rng), n01(rng), n01(rng)).normalized();
    const render::RenderedFrame f = r.render(p, 1000 + k);
    hits += f.noise.cosmic_ray_hits;
    const ExtractResult ex = extract_stars(to_mat(f.image), options(c));
    std::vector<bool> used(ex.stars.size(), false);
    for (const TruthStar& t : f.truth) {
      noise.flux_e = t.flux_e;
      const bool must_find = star_snr(noise) >= 10.0 && !(t.flags & kTruthPartlyOutside);
      bool found = false;
      for (std::size_t j = 0; j < ex.stars.size(); ++j) {
        if (std::hypot(ex.stars[j].x - t.x_px, ex.stars[j].y - t.y_px) < 1.5) found = used[j] = true;
      }
      bright += must_find;
      found_bright += must_find && found;
    }
    // A detection within 2.5 px of any truth source (of any brightness) is not false.
    for (std::size_t j = 0; j < ex.stars.size(); ++j) {
      if (used[j]) continue;
      bool near_truth = false;
      for (const TruthStar& t : f.truth)
        near_truth = near_truth || std::hypot(ex.stars[j].x - t.x_px, ex.stars[j].y - t.y_px) < 2.5;
      false_det += !near_truth;
    }
  }
  const double completeness = static_cast<double>(found_bright) / bright;
  RecordProperty("completeness", std::to_string(completeness));
  RecordProperty("false_per_frame", std::to_string(static_cast<double>(false_det) / frames));
  EXPECT_GT(bright, 500);
  EXPECT_GT(hits, 10);
  EXPECT_GE(completeness, 0.99);
  EXPECT_LE(static_cast<double>(false_det) / frames, 1.0);
}

TEST_F(DetectionOnRenderedFrames, SaturatedAndEdgeStarsAreFlagged) {
  SensorConfig c;
  render::FrameRenderer r(c, *index_, render::make_cpu_rasterizer(1024, 1024, 0.8));
  // Boresight at Sirius (V -1.44, 1.1e6 e-: far above the 13.5 ke- full well).
  render::Pose p;
  p.t = Epoch::parse_utc("2015-01-01T00:00:00");
  const Vec3 b = catalog::unit_vector(101.287 * M_PI / 180, -16.716 * M_PI / 180);
  const Vec3 x = Vec3::UnitZ().cross(b).normalized();
  Mat3 C;
  C << x, b.cross(x), b;
  p.q_i_s = Quat(C);
  const render::RenderedFrame f = r.render(p, 1);
  const ExtractResult ex = extract_stars(to_mat(f.image), options(c));
  ASSERT_FALSE(ex.stars.empty());
  const MeasuredStar& sirius = ex.stars.front();
  EXPECT_TRUE(sirius.flags & kStarSaturated);
  EXPECT_NEAR(sirius.x, 511.5, 1.0);
  EXPECT_NEAR(sirius.y, 511.5, 1.0);
  // Edge flags on an image with a star in the corner.
  cv::Mat img(64, 64, CV_32F, cv::Scalar(100.0f));
  img.at<float>(1, 1) = 900.0f;
  img.at<float>(0, 1) = img.at<float>(1, 0) = img.at<float>(2, 1) = img.at<float>(1, 2) = 500.0f;
  const ExtractResult corner = extract_stars(img, options(c));
  ASSERT_EQ(corner.stars.size(), 1u);
  EXPECT_TRUE(corner.stars[0].flags & kStarEdge);
}

TEST(DetectionEdgeCases, BlankNanAndZeroImagesDoNotCrash) {
  ExtractOptions o;
  const cv::Mat zero(256, 256, CV_32F, cv::Scalar(0.0f));
  EXPECT_TRUE(extract_stars(zero, o).stars.empty());
  cv::Mat nan(256, 256, CV_32F, cv::Scalar(std::nanf("")));
  EXPECT_TRUE(extract_stars(nan, o).stars.empty());
  cv::Mat partly(256, 256, CV_32F);
  cv::randn(partly, 100.0, 4.0);
  partly(cv::Rect(0, 0, 128, 256)).setTo(std::nanf(""));
  EXPECT_LE(extract_stars(partly, o).stars.size(), 1u);
  const cv::Mat saturated(256, 256, CV_32F, cv::Scalar(4095.0f));
  EXPECT_TRUE(extract_stars(saturated, o).stars.empty());
}

TEST(Cleaning, AHotPixelTakesItsNeighboursMedianANanTheBackgroundAndTheRestIsCopied) {
  cv::Mat img(64, 64, CV_32F);
  cv::RNG rng(7);
  rng.fill(img, cv::RNG::NORMAL, 100.0, 3.0);
  img.at<float>(20, 30) = 1000.0f;  // a hot pixel: far sharper than the PSF
  img.at<float>(40, 10) = std::nanf("");
  const BackgroundMap bg = estimate_background(img);
  cv::Mat out;
  DetectionStats stats;
  clean_sharp_pixels(img, bg, DetectionOptions{}, out, &stats);
  std::vector<float> nb;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx)
      if (dx || dy) nb.push_back(img.at<float>(20 + dy, 30 + dx));
  std::nth_element(nb.begin(), nb.begin() + 4, nb.end());
  EXPECT_EQ(out.at<float>(20, 30), nb[4]);
  EXPECT_NEAR(out.at<float>(40, 10), bg.level(10, 40), 1e-3);
  EXPECT_EQ(stats.cleaned_pixels, 1);  // no 5-sigma noise pixel among 4096 (2.9e-7 each)
  int changed = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) changed += !(out.at<float>(y, x) == img.at<float>(y, x));
  EXPECT_EQ(changed, 2);
  cv::Mat same = img;  // shares its pixels: cleaning in place would read cleaned neighbours
  EXPECT_THROW(clean_sharp_pixels(img, bg, DetectionOptions{}, same), std::invalid_argument);
}

TEST(Exclusion, NothingInsideTheBinnedMaskIsCleanedOrDetectedAndEverythingOutsideIs) {
  // A width that is not a multiple of the bin, so that the last binned column is partly outside the image.
  cv::Mat img(72, 1023, CV_32F);
  cv::RNG rng(11);
  rng.fill(img, cv::RNG::NORMAL, 100.0, 3.0);
  cv::Mat excl(18, 256, CV_8U, cv::Scalar(0));  // binned by 4: pixel (x, y) reads excl(y / 4, x / 4)
  excl.colRange(50, 60).setTo(1);               // pixels 200-239
  excl.col(100).setTo(1);                       // 400-403
  excl.col(255).setTo(1);                       // 1020-1022
  // Hot pixels on both sides of each edge of the mask; (row, column, excluded).
  const std::vector<std::array<int, 3>> hot = {{30, 199, 0}, {30, 200, 1}, {34, 239, 1}, {34, 240, 0},  {20, 399, 0},
                                               {30, 400, 1}, {34, 403, 1}, {40, 404, 0}, {30, 1019, 0}, {30, 1021, 1}};
  for (const auto& [y, x, in] : hot) img.at<float>(y, x) = 1000.0f;
  // Stars (a Gaussian of 1 px, wider than the detection's PSF: not sharp) outside and inside the mask.
  const std::vector<std::array<int, 3>> stars = {{56, 150, 0}, {56, 220, 1}, {56, 600, 0}};
  for (const auto& [y0, x0, in] : stars)
    for (int dy = -4; dy <= 4; ++dy)
      for (int dx = -4; dx <= 4; ++dx)
        img.at<float>(y0 + dy, x0 + dx) += static_cast<float>(2000.0 * std::exp(-0.5 * (dx * dx + dy * dy)));
  const BackgroundMap bg = estimate_background(img);
  const DetectionOptions o;
  for (const bool masked : {false, true}) {
    SCOPED_TRACE(masked ? "masked" : "unmasked");
    DetectionWorkspace ws;
    if (masked) ws.exclude = excl, ws.exclude_shift = 2;
    cv::Mat clean;
    DetectionStats stats;
    clean_sharp_pixels(img, bg, o, clean, &stats, &ws);
    int expected_cleaned = 0;
    for (const auto& [y, x, in] : hot) {
      const bool kept = masked && in;
      expected_cleaned += !kept;
      EXPECT_EQ(clean.at<float>(y, x) == 1000.0f, kept) << "hot pixel at x " << x;
    }
    EXPECT_EQ(stats.cleaned_pixels, expected_cleaned);
    const std::vector<Candidate> cands = detect_sources(clean, bg, o, nullptr, &ws);
    std::vector<int> found;
    for (const Candidate& c : cands) found.push_back(c.x);
    std::sort(found.begin(), found.end());
    std::vector<int> expected;
    for (const auto& [y0, x0, in] : stars)
      if (!(masked && in)) expected.push_back(x0);
    EXPECT_EQ(found, expected);
  }
}

TEST_F(DetectionOnRenderedFrames, Real8BitPngInputWorks) {
  SensorConfig c;
  render::FrameRenderer r(c, *index_, render::make_cpu_rasterizer(1024, 1024, 0.8));
  render::Pose p;
  p.t = Epoch::parse_utc("2015-01-01T00:00:00");
  p.q_i_s = Quat(0.3, -0.2, 0.9, 0.1).normalized();
  const render::RenderedFrame f = r.render(p, 2);
  cv::Mat img8;
  // An 8-bit PNG as a camera with an 8-bit output might write it: DN - 50, clipped to 0-255.
  to_mat(f.image).convertTo(img8, CV_8U, 1.0, -50.0);
  const std::string path = (std::filesystem::temp_directory_path() / "starfix_8bit.png").string();
  ASSERT_TRUE(cv::imwrite(path, img8));
  const LoadedImage loaded = load_image(path);
  EXPECT_EQ(loaded.dn.type(), CV_32F);
  EXPECT_FALSE(loaded.header);
  ExtractOptions o = options(c);
  o.detection.saturation_dn = 255.0;
  const ExtractResult ex = extract_stars(loaded.dn, o);
  // The brightest unsaturated truth stars are found at their positions.
  int matched = 0;
  for (const TruthStar& t : f.truth) {
    if (t.flux_e < 3000 || t.flux_e > 15000 || (t.flags & kTruthPartlyOutside)) continue;
    for (const auto& s : ex.stars) matched += std::hypot(s.x - t.x_px, s.y - t.y_px) < 0.5;
  }
  EXPECT_GE(matched, 3);
  EXPECT_THROW(load_image("/nonexistent.png"), std::runtime_error);
}

}  // namespace
}  // namespace starfix::starid
