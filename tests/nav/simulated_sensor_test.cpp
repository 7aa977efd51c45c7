// The simulated star sensor's refraction errors: white per frame, plus (when asked) a part c sigma common to a star's
// frames in a window, as measured on images. Checked on the paper's trajectory with a dense random sky: the RMS of a
// star's window mean over its sigma is sqrt(c^2 + 1/N), the scatter about that mean is the white sigma, and the
// reported sigma is the white one, with c beside it. Sharing the ray-traced stars between trials changes nothing.
#include "starfix/nav/simulated_sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <numbers>

#include "starfix/core/units.hpp"
#include "support/paper_trajectory.hpp"
#include "support/random_sky.hpp"

namespace starfix::nav {
namespace {

const Trajectory& truth() {
  return test_support::paper_trajectory();
}

using test_support::random_sky;

struct WindowStats {
  double mean_rms = 0.0;     // RMS over star-windows of (window mean error) / sigma
  double scatter_rms = 0.0;  // RMS of (error - its window mean) / sigma
  double reported_over_sigma = 0.0;
  double reported_common = -1.0;
  int star_windows = 0;
};

WindowStats run(double c) {
  const Trajectory& tr = truth();
  auto atmosphere = RefractionTable::us76();
  SimulatedSensorConfig cfg;
  cfg.refraction_sigma_arcsec = 1.0;
  cfg.correlated_refraction_fraction = c;
  SimulatedStarSensor sensor(tr, random_sky(80000), atmosphere, cfg, 77);
  const double sigma = cfg.refraction_sigma_arcsec * kArcsec;
  WindowStats st;
  double sum_mean2 = 0.0, sum_scatter2 = 0.0;
  int n_scatter = 0;
  for (std::size_t w = 0; w < tr.spec.windows.size(); ++w) {
    // Errors per star: measured R minus the true bending at the same pose (the same star order in both lists).
    std::map<std::size_t, std::vector<double>> errors;
    for (std::size_t k = tr.index(tr.spec.windows[w].start_s); k <= tr.index(tr.spec.windows[w].end_s); k += 20) {
      const TruthSample& s = tr.samples[k];
      const std::vector<GrazingStar> stars = sensor.grazing_stars(s);
      const std::optional<StarEpoch> ep = sensor(s, NavSolution{}, w);
      EXPECT_TRUE(ep.has_value());
      if (!ep) continue;
      EXPECT_EQ(ep->refraction.size(), stars.size());
      for (std::size_t j = 0; j < stars.size() && j < ep->refraction.size(); ++j) {
        errors[stars[j].index].push_back((ep->refraction[j].refraction_rad - stars[j].refracted.bending_rad) / sigma);
        st.reported_over_sigma = ep->refraction[j].sigma_centroid_rad / sigma;
        st.reported_common = ep->refraction[j].common_fraction;
      }
    }
    for (const auto& [star, e] : errors) {
      if (e.size() < 50) continue;  // a star seen through (nearly) the whole window
      double m = 0.0;
      for (double x : e) m += x;
      m /= static_cast<double>(e.size());
      sum_mean2 += m * m;
      for (double x : e) sum_scatter2 += (x - m) * (x - m);
      n_scatter += static_cast<int>(e.size());
      ++st.star_windows;
    }
  }
  st.mean_rms = std::sqrt(sum_mean2 / std::max(1, st.star_windows));
  st.scatter_rms = std::sqrt(sum_scatter2 / std::max(1, n_scatter));
  std::cout << "c " << c << ": " << st.star_windows << " star-windows, window-mean RMS " << st.mean_rms
            << ", scatter RMS " << st.scatter_rms << "\n";
  return st;
}

TEST(SimulatedStarSensor, RefractionErrorsShareAPartWithinAWindow) {
  const WindowStats st = run(0.3);
  ASSERT_GE(st.star_windows, 40);
  // Frames at 10 Hz (every 20th IMU sample), 101 per window: sqrt(0.09 + 1/101) = 0.316 for a star seen
  // throughout. With >= 40 star-windows the RMS is known to ~+-0.035 (1 sigma); the bounds are +-3 sigma.
  EXPECT_NEAR(st.mean_rms, 0.316, 0.11);
  EXPECT_NEAR(st.scatter_rms, 1.0, 0.05);
  // The sigma is the white one; the common part is reported beside it, for the filter to weigh.
  EXPECT_NEAR(st.reported_over_sigma, 1.0, 1e-12);
  EXPECT_EQ(st.reported_common, 0.3);
}

TEST(SimulatedStarSensor, WithoutTheCommonPartWindowMeansAverageDown) {
  const WindowStats st = run(0.0);
  ASSERT_GE(st.star_windows, 40);
  EXPECT_NEAR(st.mean_rms, 1.0 / std::sqrt(101.0), 0.035);  // 0.0995
  EXPECT_NEAR(st.scatter_rms, 1.0, 0.05);
  EXPECT_NEAR(st.reported_over_sigma, 1.0, 1e-12);
  EXPECT_EQ(st.reported_common, 0.0);
}

TEST(SimulatedStarSensor, SharedCacheChangesNothing) {
  // Sensors that share the ray-traced stars of each epoch give, seed for seed, the epochs of one that traces its own.
  const Trajectory& tr = truth();
  auto atmosphere = RefractionTable::us76();
  auto sky = random_sky(80000);
  SimulatedSensorConfig cfg;
  cfg.correlated_refraction_fraction = 0.15;
  auto cache = std::make_shared<GrazingStarCache>();
  SimulatedStarSensor warm(tr, sky, atmosphere, cfg, 1, nullptr, cache);
  SimulatedStarSensor cached(tr, sky, atmosphere, cfg, 2, nullptr, cache);
  SimulatedStarSensor own(tr, sky, atmosphere, cfg, 2);
  const std::size_t w = 2;
  int refraction_stars = 0;
  for (std::size_t k = tr.index(tr.spec.windows[w].start_s); k <= tr.index(tr.spec.windows[w].end_s); k += 100) {
    const TruthSample& s = tr.samples[k];
    warm(s, NavSolution{}, w);  // fills the cache
    const std::optional<StarEpoch> a = cached(s, NavSolution{}, w), b = own(s, NavSolution{}, w);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->q_i_s.coeffs(), b->q_i_s.coeffs());
    ASSERT_EQ(a->refraction.size(), b->refraction.size());
    for (std::size_t j = 0; j < a->refraction.size(); ++j) {
      EXPECT_EQ(a->refraction[j].refraction_rad, b->refraction[j].refraction_rad);
      EXPECT_EQ(a->refraction[j].u_star_i, b->refraction[j].u_star_i);
    }
    refraction_stars += static_cast<int>(a->refraction.size());
  }
  EXPECT_GT(refraction_stars, 10);  // the comparison had something to compare
}

}  // namespace
}  // namespace starfix::nav
