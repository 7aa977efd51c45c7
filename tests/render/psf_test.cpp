#include "starfix/render/psf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace starfix::render {
namespace {

// Simpson integration of the Gaussian over one pixel: an independent value of E(d).
double simpson_pixel(double d, double sigma) {
  const int n = 2000;
  const double a = d - 0.5, h = 1.0 / n;
  auto g = [&](double t) {
    return std::exp(-0.5 * t * t / (sigma * sigma)) / (std::sqrt(2 * std::numbers::pi) * sigma);
  };
  double s = g(a) + g(a + 1.0);
  for (int k = 1; k < n; ++k) s += (k % 2 ? 4.0 : 2.0) * g(a + k * h);
  return s * h / 3.0;
}

TEST(Psf, PixelFractionMatchesNumericalIntegral) {
  for (double sigma : {0.5, 0.8, 1.0, 2.0}) {
    for (double d = -6.0; d <= 6.0; d += 0.37) {
      const double ref = simpson_pixel(d, sigma);
      EXPECT_NEAR(psf_pixel_fraction(d, sigma), ref, 1e-12 + 1e-9 * ref) << sigma << " " << d;
    }
  }
}

TEST(Psf, TailsKeepRelativePrecision) {
  // Far in the tail, one-sided erfc keeps ~1e-15 relative; a difference of erf values near 1 would return 0.
  const double sigma = 0.8, d = 7.0;
  const double ref = simpson_pixel(d, sigma);
  EXPECT_GT(ref, 0.0);
  EXPECT_NEAR(psf_pixel_fraction(d, sigma) / ref, 1.0, 1e-6);
  EXPECT_NEAR(psf_pixel_fraction(-d, sigma) / ref, 1.0, 1e-6);
}

TEST(Psf, FractionsSumToOneOverTheStamp) {
  const double sigma = 0.8;
  const int r = stamp_radius_px(sigma);
  for (double x0 : {0.0, 0.25, -0.5, 0.4999}) {
    double sum = 0.0;
    for (int i = -r; i <= r; ++i) sum += psf_pixel_fraction(i - x0, sigma);
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
}

TEST(Psf, PhotometryDesignPoint) {
  const SensorConfig c;
  // models.md section 6: V = 6 gives ~1160 e-, V = 0 ~2.9e5 e- per 0.1 s frame.
  EXPECT_NEAR(electrons_from_vmag(c, 6.0), 1164.1, 0.5);
  EXPECT_NEAR(electrons_from_vmag(c, 0.0), 2.92e5, 0.01e5);
  EXPECT_NEAR(electrons_from_vmag(c, 5.0) / electrons_from_vmag(c, 6.0), std::pow(10.0, 0.4), 1e-12);
}

TEST(Psf, SmearConservesFluxAndSpansTheTrack) {
  const std::vector<StarSpot> spots{{100.0, 200.0, 1000.0, 4.0, -2.0}};
  const auto sub = expand_smear(spots, 0.8);
  ASSERT_GE(sub.size(), 23u);  // 4.47 px / (0.2 px) steps
  double flux = 0.0, mx = 0.0, my = 0.0;
  for (const auto& s : sub) {
    flux += s.flux_e;
    mx += s.x_px * s.flux_e;
    my += s.y_px * s.flux_e;
  }
  EXPECT_NEAR(flux, 1000.0, 1e-9);
  EXPECT_NEAR(mx / flux, 100.0, 1e-9);  // the mean position is the mid-exposure one
  EXPECT_NEAR(my / flux, 200.0, 1e-9);
  EXPECT_NEAR(sub.back().x_px - sub.front().x_px, 4.0 * (1.0 - 1.0 / static_cast<double>(sub.size())), 1e-9);
}

}  // namespace
}  // namespace starfix::render
