#include "starfix/render/rasterizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace starfix::render {
namespace {

constexpr int kW = 1024, kH = 1024;
constexpr double kSigma = 0.8;

std::vector<StarSpot> random_spots(int n, std::uint64_t seed, double margin) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(margin, kW - 1 - margin), uy(margin, kH - 1 - margin), mag(0.0, 8.0);
  std::vector<StarSpot> spots;
  for (int k = 0; k < n; ++k) spots.push_back({ux(rng), uy(rng), 2.9e5 * std::pow(10.0, -0.4 * mag(rng))});
  return spots;
}

class OsmesaVsCpu : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    gl_ = make_osmesa_rasterizer(kW, kH, kSigma).release();
    cpu_ = make_cpu_rasterizer(kW, kH, kSigma).release();
  }
  static void TearDownTestSuite() {
    delete gl_;
    delete cpu_;
  }
  static StarRasterizer* gl_;
  static StarRasterizer* cpu_;
};
StarRasterizer* OsmesaVsCpu::gl_ = nullptr;
StarRasterizer* OsmesaVsCpu::cpu_ = nullptr;

TEST_F(OsmesaVsCpu, PixelsAgreeToOnePartIn1e5AboveOneElectron) {
  // Stars everywhere, including partly outside the image (margin -10 px).
  const auto spots = random_spots(500, 31, -10.0);
  const ElectronImage a = gl_->draw(spots), b = cpu_->draw(spots);
  ASSERT_EQ(a.e.size(), b.e.size());
  double worst = 0.0;
  int compared = 0;
  for (std::size_t k = 0; k < a.e.size(); ++k) {
    if (b.e[k] > 1.0) {
      worst = std::max(worst, static_cast<double>(std::abs(a.e[k] - b.e[k]) / b.e[k]));
      ++compared;
    } else {
      ASSERT_LT(std::abs(a.e[k] - b.e[k]), 1e-5) << k;
    }
  }
  EXPECT_GT(compared, 5000);
  EXPECT_LT(worst, 1e-5);
  RecordProperty("worst_relative_difference", std::to_string(worst));
}

TEST_F(OsmesaVsCpu, NoiseFreeCentroidsMatchTruth) {
  // Isolated stars: a full-stamp centre of gravity of a pixel-integrated Gaussian is biased by
  // < 1e-6 px at sigma 0.8 (models.md section 7 S-curve), so it measures where GL put the star.
  const int r = stamp_radius_px(kSigma);
  std::vector<StarSpot> spots;
  std::mt19937_64 rng(32);
  std::uniform_real_distribution<double> frac(-0.5, 0.5);
  for (int gy = 0; gy < 20; ++gy)
    for (int gx = 0; gx < 20; ++gx)
      spots.push_back({30.0 + 48.0 * gx + frac(rng), 30.0 + 48.0 * gy + frac(rng), 5000.0});
  const ElectronImage img = gl_->draw(spots);
  double worst = 0.0;
  for (const auto& s : spots) {
    double sum = 0, sx = 0, sy = 0;
    const int ci = static_cast<int>(std::lround(s.x_px)), cj = static_cast<int>(std::lround(s.y_px));
    for (int j = cj - r; j <= cj + r; ++j)
      for (int i = ci - r; i <= ci + r; ++i) {
        sum += img.at(i, j);
        sx += i * static_cast<double>(img.at(i, j));
        sy += j * static_cast<double>(img.at(i, j));
      }
    worst = std::max({worst, std::abs(sx / sum - s.x_px), std::abs(sy / sum - s.y_px)});
    EXPECT_NEAR(sum, 5000.0, 5000.0 * 2e-6);  // flux conservation
  }
  EXPECT_LT(worst, 1e-4);
}

TEST_F(OsmesaVsCpu, StarsPartlyOutsideLoseExactlyTheOutsidePart) {
  // A star at x0 near the left edge keeps the fraction Phi((x0 + 0.5)/sigma) of its flux (edge at x = -0.5).
  for (StarRasterizer* r : {gl_, cpu_}) {
    for (double x0 : {-2.0, -0.7, 0.0, 0.3, 1.5}) {
      const ElectronImage img = r->draw({{x0, 500.2, 1e4}});
      double sum = 0.0;
      for (int j = 480; j < 520; ++j)
        for (int i = 0; i < 20; ++i) sum += img.at(i, j);
      const double inside = 0.5 * std::erfc(-(x0 + 0.5) / (std::numbers::sqrt2 * kSigma));
      EXPECT_NEAR(sum / 1e4, inside, 2e-6) << r->name() << " x0 = " << x0;
    }
    // Bottom-right corner: both axes cut.
    const ElectronImage img = r->draw({{kW - 0.8, kH - 0.4, 1e4}});
    double sum = 0.0;
    for (int j = kH - 20; j < kH; ++j)
      for (int i = kW - 20; i < kW; ++i) sum += img.at(i, j);
    const double fx = 0.5 * std::erfc((kW - 0.8 - (kW - 0.5)) / (std::numbers::sqrt2 * kSigma));
    const double fy = 0.5 * std::erfc((kH - 0.4 - (kH - 0.5)) / (std::numbers::sqrt2 * kSigma));
    EXPECT_NEAR(sum / 1e4, fx * fy, 2e-6) << r->name();
  }
}

TEST_F(OsmesaVsCpu, RowsAreNotFlipped) {
  const ElectronImage img = gl_->draw({{10.0, 3.0, 100.0}});
  EXPECT_NEAR(img.at(10, 3), 100.0 * std::pow(std::erf(0.5 / (std::numbers::sqrt2 * kSigma)), 2), 1e-4);
  EXPECT_LT(img.at(10, kH - 4), 1e-6f);
}

TEST_F(OsmesaVsCpu, EmptyListGivesABlackImage) {
  const ElectronImage img = gl_->draw({});
  for (float v : img.e) ASSERT_EQ(v, 0.0f);
}

}  // namespace
}  // namespace starfix::render
