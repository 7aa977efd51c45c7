#include "starfix/sim/centroid_tune.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "starfix/config/sensor_yaml.hpp"
#include "support/default_files.hpp"

namespace starfix::sim {
namespace {

TEST(Sweep, ParsesRangesAndLists) {
  const Sweep a = parse_sweep("psf_sigma=0.5:1.0:0.1");
  ASSERT_EQ(a.values.size(), 6u);
  EXPECT_NEAR(a.values.back(), 1.0, 1e-12);
  const Sweep b = parse_sweep("snr=10,20,50");
  EXPECT_EQ(b.values, (std::vector<double>{10, 20, 50}));
  EXPECT_THROW(parse_sweep("snr"), std::invalid_argument);
  EXPECT_THROW(parse_sweep("snr=1:0:1"), std::invalid_argument);
  EXPECT_THROW(parse_sweep("snr=ten"), std::invalid_argument);
  EXPECT_THROW(parse_sweep("colour=1"), std::invalid_argument);
  EXPECT_EQ(sweep_points({a, b}).size(), 18u);
}

TEST(CentroidTune, GaussAtTheBoundAndCog3ShowsItsSCurveFloor) {
  TuneSettings s;
  s.algorithms = {"gauss", "cog3"};
  s.stars = 1500;
  s.rasterizer = "cpu";
  TunePoint p;
  p.params = {{"psf_sigma", 0.8}, {"snr", 150.0}};
  const auto rows = run_tune_point(s, p, 0);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].n_stars, 1500);
  EXPECT_NEAR(rows[0].snr, 150.0, 1e-6);
  // 1500 stars: the ratio is known to ~2 %.
  EXPECT_NEAR(rows[0].ratio, 1.0, 0.07);
  // 3x3 CoG at sigma 0.8: the window truncates the PSF. Its bias at phase x0 (window centred on the nearest
  // pixel) is sum_i i E(i - x0) / sum_i E(i - x0) - x0, i = -1..1; near |x0| = 0.5 noise decides which pixel is
  // the brightest, so the comparison stops at 0.4. The RMS over phase is the 0.09 px floor of models.md section 7.
  const auto& bias = rows[1].scurve_bias_px;
  double rms = 0.0;
  for (std::size_t b = 0; b < bias.size(); ++b) {
    const double x0 = (b + 0.5) / bias.size() - 0.5;
    double num = 0.0, den = 0.0;
    for (int i = -1; i <= 1; ++i) {
      const double e = 0.5 * (std::erfc((i - x0 - 0.5) / (std::sqrt(2.0) * 0.8)) -
                              std::erfc((i - x0 + 0.5) / (std::sqrt(2.0) * 0.8)));
      num += i * e;
      den += e;
    }
    if (std::abs(x0) < 0.4) {
      EXPECT_NEAR(bias[b], num / den - x0, 0.01) << "phase " << x0;
    }
    rms += bias[b] * bias[b] / bias.size();
  }
  EXPECT_NEAR(std::sqrt(rms), 0.09, 0.015);
  EXPECT_GT(rows[1].ratio, 3.0);
  EXPECT_DOUBLE_EQ(rows[0].saturated_fraction, 0.0);
}

TEST(CentroidTune, GradientSweepShowsTheLevelFitsBiasAndThePlaneRemovesIt) {
  // The limb glow 25 km up: 0.35 e- per pixel along y on 20 e- of dark and glow. 1400 stars of SNR 40.
  TuneSettings s;
  s.algorithms = {"gauss_level", "gauss", "cog5"};
  s.stars = 1400;
  s.rasterizer = "cpu";
  TunePoint p;
  p.params = {{"snr", 40.0}, {"background", 20.0}, {"gradient", 0.35}};
  const auto rows = run_tune_point(s, p, 0);
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& r : rows) {
    EXPECT_EQ(r.n_stars, 1400) << r.algorithm;
    EXPECT_DOUBLE_EQ(r.gradient_e_px, 0.35);
  }
  // Up the slope by ~0.15 sigma for the level fit; the plane (gauss chooses it from the background map) at 0.
  EXPECT_GT(rows[0].bias_y_px / rows[0].crlb_px, 0.1);
  EXPECT_DOUBLE_EQ(rows[0].plane_fraction, 0.0);
  EXPECT_GT(rows[1].plane_fraction, 0.95);
  // Three standard errors of the mean (rms error / sqrt(n), ~0.027 of the bound).
  EXPECT_LT(std::abs(rows[1].bias_y_px / rows[1].crlb_px), 3.0 * rows[1].ratio / std::sqrt(1400.0));
  // The plane's two slopes cost ~3 % of sigma: still at the bound within the Monte Carlo's ~2 %.
  EXPECT_LT(rows[1].ratio, 1.1);
  // A centre of gravity subtracts the level at the star: the slope moves it further than the level fit.
  EXPECT_GT(rows[2].bias_y_px, rows[0].bias_y_px);

  // The plane must stay above zero over the band: a background too small for the gradient is refused.
  p.params = {{"snr", 40.0}, {"background", 5.0}, {"gradient", 0.35}};
  EXPECT_THROW(run_tune_point(s, p, 0), std::invalid_argument);
}

TEST(CentroidTune, UnderAGlowProfileTheGaussFitTakesItsPlaneAndStaysAtTheBound) {
  // The limb glow as it is under a refraction star of the low-noise sensor: 25 e- falling by e every 14 px (the
  // glow's 8 km seen from ~3000 km). Each star's bound is that of its own row's level.
  TuneSettings s;
  s.sensor = config::load_sensor_config(std::string(STARFIX_SOURCE_DIR) + "/assets/sensors/low_noise_f1.yaml");
  s.algorithms = {"gauss", "cog5"};
  s.stars = 3000;
  s.rasterizer = "cpu";
  TunePoint glow, flat;
  glow.params = {{"mag", 6.5}, {"background", 25.0}, {"glow_scale", 14.0}};
  flat.params = {{"mag", 6.5}, {"background", 25.0}};
  const auto g = run_tune_point(s, glow, 0), f = run_tune_point(s, flat, 1);
  EXPECT_EQ(g[0].failures, 0);
  EXPECT_DOUBLE_EQ(g[0].glow_scale_px, 14.0);
  EXPECT_GT(g[0].plane_fraction, 0.95);
  EXPECT_LT(f[0].plane_fraction, 0.05);
  // The rows' levels are 25 e- times e^(16/14), 1 and e^(-16/14): their bounds' RMS is above the flat field's.
  EXPECT_GT(g[0].crlb_px, 1.02 * f[0].crlb_px);
  EXPECT_LT(g[0].ratio, 1.1);
  EXPECT_LT(std::abs(g[0].bias_y_px) / g[0].crlb_px, 3.0 * g[0].ratio / std::sqrt(3000.0));
  // A centre of gravity subtracts one level: the glow's slope pulls it towards the brighter side (-y).
  EXPECT_LT(g[1].bias_y_px / g[1].crlb_px, -0.5);
  EXPECT_LT(std::abs(f[1].bias_y_px) / f[1].crlb_px, 0.1);
  // A steeper glow (50 e- falling by e every 10 px): started from the map's level, which between mesh centres sits
  // far above such a profile, a third to two thirds of these stars failed; from the ring of its window none do.
  TunePoint steep;
  steep.params = {{"mag", 6.5}, {"background", 50.0}, {"glow_scale", 10.0}};
  const auto st = run_tune_point(s, steep, 2);
  EXPECT_EQ(st[0].failures, 0);
  EXPECT_LT(st[0].ratio, 1.1);
  EXPECT_THROW(run_tune_point(s, TunePoint{{{"background", 25.0}, {"glow_scale", 14.0}, {"gradient", 0.1}}}, 0),
               std::invalid_argument);
}

}  // namespace
}  // namespace starfix::sim
