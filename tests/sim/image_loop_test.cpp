// End to end on a short scenario (one window of 7 frames at 2 Hz): the frames render, solve and measure refraction
// stars, and the filter fed with them converges as it does with simulated measurements of the same trial.
#include "starfix/sim/image_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <random>

#include "starfix/config/sensor_yaml.hpp"
#include "starfix/core/units.hpp"
#include "starfix/nav/information_filter.hpp"
#include "starfix/nav/simulated_sensor.hpp"
#include "starfix/sim/monte_carlo.hpp"
#include "starfix/sim/trial_store.hpp"
#include "support/default_files.hpp"
#include "support/paper_trajectory.hpp"
#include "support/random_sky.hpp"

namespace starfix::sim {
namespace {

struct ShortRun {
  config::Scenario sc = config::load_scenario(
      test::default_scenario_file(), {"windows=[{start_s: 1000.0, end_s: 1003.0, azimuth_deg: 90.0, "
                                      "azimuth_search_deg: 90.0, tangent_height_km: 35.0, limb_offset_px: 350.0}]",
                                      "star_sensor.rate_hz=2"});
  SensorConfig sensor = config::load_sensor_config(test::default_sensor_file());
  CatalogueDirections stars;
  nav::Trajectory truth;
  ImageLoopResources resources;
  std::shared_ptr<const TrialImages> images;
  std::uint64_t seed = nav::trial_seed(3, 0);
  ShortRun() {
    sc.sensor_file = test::default_sensor_file();
    stars =
        catalogue_directions(test::built_catalog_file(), Epoch::parse_utc(sc.trajectory.launch_utc), sc.star_mag_limit);
    truth = nav::generate_trajectory(sc.trajectory, CameraModel(sensor.camera),
                                     refraction_information_score(stars, sc, sensor));
    resources = load_image_loop_resources(sensor, test::built_catalog_file(), "", sc);
    ImageLoop loop(sensor, resources, truth, sc);
    images = std::make_shared<const TrialImages>(loop.run(0, seed));
  }
};

const ShortRun& run() {
  static const ShortRun r;
  return r;
}

TEST(EndToEnd, FramesSolveWithTheirReportedAccuracy) {
  const ShortRun& r = run();
  ASSERT_EQ(r.images->frames.size(), 7u);
  double nees = 0.0;
  for (const auto& f : r.images->frames) {
    EXPECT_EQ(f.status, "ok") << "t " << f.t_s;
    EXPECT_GT(f.n_matched, 15);
    nees += f.error_arcsec.cwiseQuotient(f.sigma_arcsec).squaredNorm() / 7.0;
    EXPECT_LT(std::hypot(f.error_arcsec.x(), f.error_arcsec.y()), 2.0);
  }
  EXPECT_LT(nees, 8.0);  // 3 expected; chi-square(21)/7 stays below 8 with probability > 0.999
  EXPECT_EQ(r.images->frames.front().mode, "lis");
  EXPECT_EQ(r.images->frames.back().mode, "track");
}

TEST(EndToEnd, TheNoiseSeedDrawsOtherFramesOfTheSameTrial) {
  const ShortRun& r = run();
  const auto frames_with = [&r](std::uint64_t noise_seed) {
    config::Scenario sc = r.sc;
    sc.noise_seed = noise_seed;
    ImageLoop loop(r.sensor, r.resources, r.truth, sc);
    return loop.run(0, r.seed).frames;
  };
  const std::vector<FrameRecord> again = frames_with(0), other = frames_with(5);
  ASSERT_EQ(again.size(), r.images->frames.size());
  ASSERT_EQ(other.size(), r.images->frames.size());
  for (std::size_t i = 0; i < again.size(); ++i) {
    const FrameRecord& f = r.images->frames[i];
    EXPECT_EQ(again[i].error_arcsec, f.error_arcsec) << "frame " << i << ": noise_seed 0 is the trial's own draw";
    EXPECT_EQ(other[i].t_s, f.t_s);
    EXPECT_EQ(other[i].status, "ok");
    // Another draw: every frame's error moves by about its sigma (the same pose, the same stars).
    EXPECT_NE(other[i].error_arcsec.x(), f.error_arcsec.x()) << "frame " << i;
    EXPECT_NE(other[i].error_arcsec.z(), f.error_arcsec.z()) << "frame " << i;
  }
}

TEST(EndToEnd, FilterWithImagesConvergesAsWithSimulatedMeasurements) {
  const ShortRun& r = run();
  const nav::StarSensorSource simulated = simulated_sensor_factory(r.truth, r.stars, r.sc, r.sensor)(11);
  const nav::TrialResult with_images =
      nav::run_trial(r.truth, r.sc.nav, nav::Case::rcns, true, r.seed, ImageLoop::replay(r.images, r.truth, r.sc));
  const nav::TrialResult with_sim = nav::run_trial(r.truth, r.sc.nav, nav::Case::rcns, true, r.seed, simulated);
  EXPECT_EQ(with_images.attitude.fused, 7);
  EXPECT_EQ(with_images.frames_failed, 0);
  EXPECT_GT(with_images.refraction.fused, 0);
  // At the window's end both runs have collapsed the attitude uncertainty from ~18" to ~1-2". The images' is the
  // larger: their frames carry the window-correlated error (docs/e2e.md), ~2x in roll for 7 frames.
  const std::size_t j = static_cast<std::size_t>(1003.0 / r.sc.nav.filter.output_interval_s) - 1;
  ASSERT_NEAR(with_images.t[j], 1003.0, 1e-9);
  const double s_img = with_images.sigma[j].segment<3>(nav::ix::th).norm() / kArcsec;
  const double s_sim = with_sim.sigma[j].segment<3>(nav::ix::th).norm() / kArcsec;
  EXPECT_LT(s_img, 3.0);
  EXPECT_LT(s_sim, 3.0);
  EXPECT_LT(std::max(s_img, s_sim) / std::min(s_img, s_sim), 3.0);
  EXPECT_LT(with_images.error[j].segment<3>(nav::ix::th).norm() / kArcsec, 3.0 * s_img);
  // Consistent at the window's end (15 states, 99.9 % bound).
  EXPECT_LT(with_images.nees_window_end.front(), nav::chi2_quantile(0.999, nav::kNavStates));
  EXPECT_LT(with_sim.nees_window_end.front(), nav::chi2_quantile(0.999, nav::kNavStates));
}

TEST(EndToEnd, RefractionStarErrorsMatchTheirReportedSigma) {
  const ShortRun& r = run();
  const RefractionErrorStats st = refraction_error_stats(*r.images, r.truth, *RefractionTable::us76());
  ASSERT_GE(st.stars, 15);
  // Normalised by the centroid sigma, against the ray-traced truth at the true pose (chi-square bounds for ~40).
  EXPECT_GT(st.rms_normalised, 0.6);
  EXPECT_LT(st.rms_normalised, 1.5);
}

// Simulated refraction stars on the paper's trajectory (a dense random sky, 10 Hz in the six windows) with a part
// 0.3 sigma common to each star's frames in a window and a bias of `bias` sigma shared by all stars; `outlier`
// sigma more on the first star of the first frame, and a trend rising by `trend` sigma across each window (nil at
// its middle).
// The simulator's epochs, traced once for every variant below.
const TrialImages& synthetic_epochs() {
  static const TrialImages images = [] {
    const nav::Trajectory& tr = test_support::paper_trajectory();
    nav::SimulatedSensorConfig cfg;
    cfg.refraction_sigma_arcsec = 1.0;
    cfg.correlated_refraction_fraction = 0.3;
    nav::SimulatedStarSensor sensor(tr, test_support::random_sky(80000), RefractionTable::us76(), cfg, 21);
    TrialImages out;
    for (std::size_t w = 0; w < tr.spec.windows.size(); ++w)
      for (std::size_t k = tr.index(tr.spec.windows[w].start_s); k <= tr.index(tr.spec.windows[w].end_s); k += 20)
        out.epochs[k] = sensor(tr.samples[k], nav::NavSolution{}, w);
    return out;
  }();
  return images;
}

TrialImages synthetic_images(double bias, double outlier = 0.0, double trend = 0.0) {
  const nav::Trajectory& tr = test_support::paper_trajectory();
  TrialImages images = synthetic_epochs();
  bool first = true;
  for (auto& [k, ep] : images.epochs) {
    const nav::TruthSample& s = tr.samples[k];
    const Mat3 C_i_s = s.q_i_b.toRotationMatrix() * tr.C_b_s;
    const auto& win = *std::find_if(tr.spec.windows.begin(), tr.spec.windows.end(),
                                    [&](const auto& w) { return s.t >= w.start_s - tr.dt && s.t <= w.end_s + tr.dt; });
    for (auto& o : ep->refraction) {
      const double R = nav::refraction_angle(s.r_i, o.u_star_i, C_i_s * o.u_obs_s);
      const double shift = bias + (first && &o == &ep->refraction.front() ? outlier : 0.0) +
                           trend * ((s.t - win.start_s) / (win.end_s - win.start_s) - 0.5);
      o.u_obs_s = C_i_s.transpose() * nav::raised_direction(s.r_i, o.u_star_i, R + shift * o.sigma_centroid_rad);
    }
    first = false;
  }
  return images;
}

RefractionErrorStats synthetic_stats(double bias, double outlier = 0.0, double trend = 0.0) {
  return refraction_error_stats(synthetic_images(bias, outlier, trend), test_support::paper_trajectory(),
                                *RefractionTable::us76());
}

TEST(EndToEnd, RefractionStatsSeparateEachStarsCommonPartFromOneSharedByAll) {
  // Per star and window m = bias + 0.3 n_star + white / sqrt(N) (and one error 10 sigma out in `shared`): the mean
  // error is the bias, and two stars of a window share only it, E[m_a m_b] = bias^2. ~120 star-windows: the bounds are
  // ~4 sigma.
  const RefractionErrorStats shared = synthetic_stats(0.5, 10.0);
  ASSERT_GE(shared.star_windows, 30);
  EXPECT_NEAR(shared.mean_normalised, 0.5, 0.2);
  EXPECT_NEAR(shared.cross_star, 0.25, 0.15);
  const RefractionErrorStats own = synthetic_stats(0.0);
  EXPECT_NEAR(own.mean_normalised, 0.0, 0.2);
  EXPECT_NEAR(own.cross_star, 0.0, 0.1);
  // Each star's own common part: c from the window RMS, sqrt(0.3^2) without the bias.
  EXPECT_NEAR(own.common_sigma, 0.3, 0.1);
  // The tails of Gaussian errors of sigma sqrt(1 + 0.3^2): 0.41 % beyond 3 (Poisson bounds ~3 sigma), none beyond 5;
  // the one error put 10 sigma out (with the bias: 4.5 / 1.04 sigma for the next, ~0.1 expected) is counted there.
  const double expected_3 = std::erfc(3.0 / std::sqrt(1.09) / std::sqrt(2.0)) * own.stars;
  EXPECT_NEAR(own.beyond_3, expected_3, 3.0 * std::sqrt(expected_3) + 1.0);
  EXPECT_EQ(own.beyond_5, 0);
  EXPECT_EQ(shared.beyond_5, 1);
  // By tangent height the bias is in every band, and the bands hold the stars grazing 20-50 km (the simulator's).
  int in_bands = 0, checked = 0;
  for (int b = 0; b < RefractionErrorStats::kHeightBands; ++b) {
    in_bands += own.band_stars[b];
    if (own.band_stars[b] < 200) continue;
    ++checked;
    EXPECT_NEAR(shared.band_sum_e[b] / shared.band_stars[b], 0.5, 0.25) << "band " << b;
    EXPECT_NEAR(own.band_sum_e[b] / own.band_stars[b], 0.0, 0.25) << "band " << b;
  }
  EXPECT_GE(in_bands, own.stars * 9 / 10);
  EXPECT_GE(checked, 4);
  // Each star-window's mean, kept for the comparison across trials: the star-windows counted above, their frames.
  ASSERT_EQ(shared.star_window_means.size(), static_cast<std::size_t>(shared.star_windows));
  double frames = 0.0, sum_m = 0.0;
  for (const auto& g : shared.star_window_means) {
    frames += g.frames;
    sum_m += g.mean_e;
    EXPECT_GE(g.tangent_height_m, 19e3);
    EXPECT_LE(g.tangent_height_m, 51e3);
  }
  EXPECT_EQ(frames, shared.sum_n);
  EXPECT_NEAR(sum_m / shared.star_windows, 0.5, 0.2);
}

// Star-windows of T trials of one scene: each frame's error e = s_g + u_gt + w, a scene part s_g ~ N(mu_window, 0.2^2)
// that every trial shares, a trial's own part u ~ N(0, 0.3^2), white unit errors over N = 40 frames; some
// star-windows in one trial only (left out). The scene part's RMS is sqrt(0.2^2 + mean mu^2), each trial's own 0.3.
TEST(EndToEnd, SceneStatsSeparateWhatEveryTrialSharesFromEachTrialsOwnPart) {
  constexpr int kTrials = 4, kStarsPerWindow = 100, kFrames = 40;
  const std::array<double, 4> mu{0.15, -0.1, 0.0, 0.05};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  std::vector<RefractionErrorStats> trials(kTrials);
  // A star-window's frames, and its mean over them as refraction_error_stats lists it.
  auto add_window = [&](RefractionErrorStats& t, int w, std::array<long, 3> dir, const std::vector<double>& e,
                        const std::vector<double>& h) {
    double sum_e = 0.0, sum_h = 0.0;
    for (std::size_t k = 0; k < e.size(); ++k) {
      t.star_frame_errors.push_back({w, dir, 1000 * static_cast<std::size_t>(w) + k, e[k], h[k]});
      sum_e += e[k], sum_h += h[k];
    }
    const auto n = static_cast<double>(e.size());
    t.star_window_means.push_back({w, dir, sum_e / n, static_cast<int>(e.size()), sum_h / n});
  };
  double sum_s2 = 0.0;
  for (int w = 0; w < 4; ++w)
    for (int star = 0; star < kStarsPerWindow; ++star) {
      const double scene = mu[w] + 0.2 * n01(rng);
      sum_s2 += scene * scene;
      for (int t = 0; t < kTrials; ++t) {
        if (star % 10 == 0 && t > 0) continue;  // seen in one trial only
        const double own = 0.3 * n01(rng);
        std::vector<double> e(kFrames), h(kFrames, 30e3);
        for (double& x : e) x = scene + own + n01(rng);
        add_window(trials[t], w, {star, -star, 1}, e, h);
      }
    }
  // Below the filter's band one star-window tens of sigma off in two trials (a blend): listed, not counted. And a
  // star-window whose mean height is in the band (28 km) with 10 of its 40 frames far below it at 12 km, -30 sigma
  // (matched to a wrong detection) in each trial: listed with them, counted by its 30 frames in the band (no scene
  // part, no trial part).
  for (int t = 0; t < 2; ++t)
    add_window(trials[t], 0, {9999, 0, 0}, std::vector<double>(kFrames, 40.0 * (t + 1)),
               std::vector<double>(kFrames, 12e3));
  for (int t = 0; t < kTrials; ++t) {
    std::vector<double> e(kFrames), h(kFrames, 33.3e3);
    for (int k = 0; k < kFrames; ++k) e[k] = k < 30 ? n01(rng) : -30.0;
    std::fill(h.begin() + 30, h.end(), 12e3);
    add_window(trials[t], 1, {8888, 0, 0}, e, h);
  }
  const SceneErrorStats st = scene_error_stats(trials, 20e3, 50e3);
  EXPECT_EQ(st.star_windows, 4 * kStarsPerWindow * 9 / 10 + 1);
  EXPECT_EQ(st.star_window_list.size(), static_cast<std::size_t>(st.star_windows + 1));
  EXPECT_DOUBLE_EQ(st.mean_trials, kTrials);
  // 361 star-windows, each mean M with the variance (0.3^2 + 1/40) / 4 about its scene part: the scene part's RMS
  // to ~0.01 (without the - V / T it would read 0.28), the trials' part (V over 3 dof, less 1/40) to ~0.005 (without
  // the 1/N 0.34). With its 12 km frames in its means the one star-window would add 7.5^2 / 361 to the square: 0.39^2.
  const double G = st.star_windows;
  EXPECT_NEAR(st.scene_sigma, std::sqrt(sum_s2 / G), 0.03);
  EXPECT_NEAR(st.trial_sigma, 0.3 * std::sqrt((G - 1) / G), 0.02);
  EXPECT_NEAR(st.scene_mean, (0.15 - 0.1 + 0.05) / 4 * (G - 1) / G, 0.04);
  ASSERT_EQ(st.windows.size(), 4u);
  for (int w = 0; w < 4; ++w) {
    EXPECT_EQ(st.windows[w].stars, kStarsPerWindow * 9 / 10 + (w == 1 ? 1 : 0));
    EXPECT_NEAR(st.windows[w].mean_scene, mu[w], 0.09) << "window " << w;  // sqrt(0.2^2 + 0.029) / sqrt(90) ~ 0.03
  }
  // The list keeps that star-window's mean over all its frames.
  for (const auto& g : st.star_window_list) {
    if (g.direction[0] == 8888) {
      EXPECT_LT(g.mean_e, -7.0);
    }
  }

  // Star-frames: a scene part of 0.5 sigma fixed per frame, unit white errors in each trial; 400 frames in the band,
  // one below it off by tens of sigma in two trials, and 100 in the band that only the two trials whose noise lifted
  // them measured: no scene part, a selection of +1 sigma each.
  std::vector<RefractionErrorStats> frames(kTrials);
  double sum_f2 = 0.0;
  for (std::size_t k = 0; k < 400; ++k) {
    const double scene = 0.5 * n01(rng);
    sum_f2 += scene * scene;
    for (int t = 0; t < kTrials; ++t) frames[t].star_frame_errors.push_back({1, {1, 2, 3}, k, scene + n01(rng), 30e3});
  }
  for (int t = 0; t < 2; ++t) frames[t].star_frame_errors.push_back({1, {1, 2, 3}, 999, 50.0 * (t + 1), 12e3});
  for (std::size_t k = 1000; k < 1100; ++k)
    for (int t = 0; t < 2; ++t) frames[t].star_frame_errors.push_back({1, {1, 2, 3}, k, 1.0 + 0.1 * n01(rng), 30e3});
  const SceneErrorStats fs = scene_error_stats(frames, 20e3, 50e3);
  EXPECT_EQ(fs.star_frames, 500);
  EXPECT_EQ(fs.star_frame_list.size(), 501u);
  EXPECT_EQ(fs.frames_in_all, 400);
  EXPECT_EQ(fs.frames_in_some, 100);
  // Each frame's mean over 4 trials has the variance 1/4 about its scene part: the RMS to ~0.03.
  EXPECT_NEAR(fs.frame_scene_sigma_all, std::sqrt(sum_f2 / 400), 0.06);
  EXPECT_NEAR(fs.frame_scene_sigma_some, 1.0, 0.02);  // M^2 - V / 2: 1 - 0.005
  EXPECT_NEAR(fs.frame_mean_some, 1.0, 0.02);
  EXPECT_NEAR(fs.frame_scene_sigma, std::sqrt((sum_f2 + 100.0) / 500), 0.06);

  // Trials that are copies of one (no noise between them) share everything: no trial part, the whole mean the scene's.
  const std::vector<RefractionErrorStats> copies(3, trials[0]);
  const SceneErrorStats same = scene_error_stats(copies, 20e3, 50e3);
  EXPECT_EQ(same.trial_sigma, 0.0);
  std::map<std::pair<int, std::array<long, 3>>, std::pair<double, int>> in_band;  // trial 0's, over its frames in band
  for (const auto& f : trials[0].star_frame_errors)
    if (f.tangent_height_m >= 20e3) {
      auto& [sum, n] = in_band[{f.window, f.direction}];
      sum += f.e, ++n;
    }
  double m2 = 0.0;
  for (const auto& [key, g] : in_band) m2 += (g.first / g.second) * (g.first / g.second);
  EXPECT_NEAR(same.scene_sigma, std::sqrt(m2 / in_band.size()), 1e-12);
}

TEST(EndToEnd, RefractionStatsSeeATrendAlongAStarsFramesThatItsWindowMeanHides) {
  // White errors give a normalised slope of RMS 1 whatever part is common to the window (0.3 here: it cancels).
  // A trend of d sigma across the window adds d^2 N / 12 for a star followed through all its N frames (less for
  // one followed through part of it). ~120 star-windows: RMS within ~0.25 (4 sigma).
  const RefractionErrorStats own = synthetic_stats(0.0);
  ASSERT_GE(own.star_windows, 30);
  EXPECT_NEAR(own.rms_window_slope_z, 1.0, 0.25);
  const double d = 1.0;
  const RefractionErrorStats trend = synthetic_stats(0.0, 0.0, d);
  EXPECT_GT(trend.rms_window_slope_z * trend.rms_window_slope_z, 1.0 + 0.25 * d * d * trend.mean_frames / 12.0)
      << "N " << trend.mean_frames;
  EXPECT_LT(trend.rms_window_slope_z * trend.rms_window_slope_z, 1.5 + d * d * trend.mean_frames / 12.0);
}

// Trials that are copies of one share all of their errors: the scene part of each star-frame is its error, and the
// replay without it leaves each refraction star at the truth (and those it has no part for as measured).
TEST(EndToEnd, ReplayWithoutTheScenePartLeavesWhatTheTrialsDoNotShare) {
  const nav::Trajectory& tr = test_support::paper_trajectory();
  auto images = std::make_shared<TrialImages>(synthetic_images(0.5));
  for (const auto& [k, ep] : images->epochs)
    for (std::size_t w = 0; w < tr.spec.windows.size(); ++w)
      if (tr.samples[k].t >= tr.spec.windows[w].start_s - tr.dt && tr.samples[k].t <= tr.spec.windows[w].end_s + tr.dt)
        images->frames.push_back({0, static_cast<int>(w), tr.samples[k].t, "ok", "track", 0, 0, 0, {}, {}, 0.0, 0.0});
  const auto atmosphere = RefractionTable::us76();
  const RefractionErrorStats one = refraction_error_stats(*images, tr, *atmosphere);
  const auto scene = std::make_shared<const SceneOffsets>(
      scene_offsets(scene_error_stats(std::vector<RefractionErrorStats>(2, one), 20e3, 50e3)));
  ASSERT_GE(scene->size(), 100u);
  config::Scenario sc = run().sc;
  const auto without = ImageLoop::replay(images, tr, sc, scene);
  const auto as_measured = ImageLoop::replay(images, tr, sc);
  int removed = 0, kept = 0;
  double sum_e = 0.0;
  for (const auto& [k, ep] : images->epochs) {
    const nav::TruthSample& s = tr.samples[k];
    const Mat3 C_i_s = s.q_i_b.toRotationMatrix() * tr.C_b_s;
    const auto a = without(s, nav::NavSolution{}, 0), b = as_measured(s, nav::NavSolution{}, 0);
    ASSERT_TRUE(a && b);
    ASSERT_EQ(a->refraction.size(), b->refraction.size());
    for (std::size_t i = 0; i < a->refraction.size(); ++i) {
      const nav::RefractionObservation& o = a->refraction[i];
      const RefractedStar rs = refract_star(s.r_i, o.u_star_i, tr.C_e_i(s.t), *atmosphere);
      const double R = nav::refraction_angle(s.r_i, o.u_star_i, C_i_s * o.u_obs_s);
      const double R_measured = nav::refraction_angle(s.r_i, o.u_star_i, C_i_s * b->refraction[i].u_obs_s);
      sum_e += (R_measured - rs.bending_rad) / o.sigma_centroid_rad;
      if (std::abs(R - R_measured) > 0.0) {
        EXPECT_NEAR((R - rs.bending_rad) / o.sigma_centroid_rad, 0.0, 1e-6);
        ++removed;
      } else {
        ++kept;
      }
    }
  }
  EXPECT_EQ(removed, static_cast<int>(scene->size()));  // every star-frame of a star-window of >= 10 frames
  EXPECT_GT(kept, 0);                                   // the stars followed through fewer
  EXPECT_NEAR(sum_e / (removed + kept), 0.5, 0.2);      // as measured: the bias
}

TEST(EndToEnd, ReplayWeighsTheWindowCommonRefractionError) {
  const ShortRun& r = run();
  config::Scenario sc = r.sc;
  sc.correlated_refraction_fraction = 0.2;
  const auto source = ImageLoop::replay(r.images, r.truth, sc);
  int checked = 0;
  for (const auto& [k, ep] : r.images->epochs) {
    if (!ep || ep->refraction.empty()) continue;
    const auto replayed = source(r.truth.samples[k], nav::NavSolution{}, 0);
    ASSERT_TRUE(replayed.has_value());
    ASSERT_EQ(replayed->refraction.size(), ep->refraction.size());
    // The sigmas as measured, and the common part for the filter to weigh by the frames it fuses of the star.
    EXPECT_EQ(replayed->refraction[0].sigma_centroid_rad, ep->refraction[0].sigma_centroid_rad);
    EXPECT_EQ(replayed->refraction[0].sigma_rad, ep->refraction[0].sigma_rad);
    EXPECT_EQ(replayed->refraction[0].common_fraction, 0.2);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(EndToEnd, ReplayPutsTheSimulatorsErrorsInPlaceOfTheImagesOnOneMeasurement) {
  const ShortRun& r = run();
  config::Scenario sc = r.sc;
  sc.replay_simulated = "refraction";
  const auto refraction = ImageLoop::replay(r.images, r.truth, sc);
  sc.replay_simulated = "attitude";
  const auto attitude = ImageLoop::replay(r.images, r.truth, sc);
  const auto atmosphere = RefractionTable::us76();
  double sum_e2 = 0.0, sum_nees = 0.0;
  int stars = 0, frames = 0;
  for (const auto& [k, measured] : r.images->epochs) {
    if (!measured) continue;
    const nav::TruthSample& s = r.truth.samples[k];
    const Mat3 C_i_s = s.q_i_b.toRotationMatrix() * r.truth.C_b_s;
    const auto with_refraction = refraction(s, nav::NavSolution{}, 0);
    const auto with_attitude = attitude(s, nav::NavSolution{}, 0);
    ASSERT_TRUE(with_refraction && with_attitude);
    // Refraction: the images' attitude and stars with their sigmas, each R a draw about the ray-traced truth along
    // the star's vertical (no error across it), the same at every call.
    EXPECT_EQ(with_refraction->q_i_s.coeffs(), measured->q_i_s.coeffs());
    ASSERT_EQ(with_refraction->refraction.size(), measured->refraction.size());
    EXPECT_EQ(refraction(s, nav::NavSolution{}, 0)->refraction.front().u_obs_s,
              with_refraction->refraction.front().u_obs_s);
    for (std::size_t i = 0; i < measured->refraction.size(); ++i) {
      const nav::RefractionObservation& o = with_refraction->refraction[i];
      EXPECT_EQ(o.u_star_i, measured->refraction[i].u_star_i);
      EXPECT_EQ(o.sigma_centroid_rad, measured->refraction[i].sigma_centroid_rad);
      const Vec3 u_obs_i = C_i_s * o.u_obs_s, up = (s.r_i - s.r_i.dot(o.u_star_i) * o.u_star_i).normalized();
      EXPECT_LT(std::abs(u_obs_i.dot(o.u_star_i.cross(up))), 1e-12);
      const RefractedStar rs = refract_star(s.r_i, o.u_star_i, r.truth.C_e_i(s.t), *atmosphere);
      const double e = (nav::refraction_angle(s.r_i, o.u_star_i, u_obs_i) - rs.bending_rad) / o.sigma_centroid_rad;
      sum_e2 += e * e;
      ++stars;
    }
    // Attitude: the images' refraction stars as measured, the attitude a draw with the reported covariance.
    ASSERT_EQ(with_attitude->refraction.size(), measured->refraction.size());
    EXPECT_EQ(with_attitude->refraction.front().u_obs_s, measured->refraction.front().u_obs_s);
    EXPECT_GT(rotation_angle_between(with_attitude->q_i_s, measured->q_i_s), 0.0);
    const Vec3 d = rotvec_from_dcm(C_i_s.transpose() * with_attitude->q_i_s.toRotationMatrix());
    sum_nees += d.dot(measured->cov_s.ldlt().solve(d));
    ++frames;
  }
  // Chi-square bounds (99.9 %): ~50 refraction stars; 7 frames, 21 degrees of freedom.
  ASSERT_GE(stars, 20);
  EXPECT_GT(sum_e2 / stars, 0.4);
  EXPECT_LT(sum_e2 / stars, 1.9);
  ASSERT_EQ(frames, 7);
  EXPECT_GT(sum_nees, nav::chi2_quantile(0.0005, 21));
  EXPECT_LT(sum_nees, nav::chi2_quantile(0.9995, 21));
}

TEST(EndToEnd, RunKeyFollowsWhatTheImagesDependOn) {
  const ShortRun& r = run();
  const std::string key = trial_run_key(r.sc, test::built_catalog_file(), r.truth, r.seed);
  config::Scenario filter_changed = r.sc;
  filter_changed.nav.filter.refraction_model_sigma_m *= 2.0;
  filter_changed.correlated_refraction_fraction = 0.5;
  filter_changed.replay_simulated = "refraction";
  EXPECT_EQ(trial_run_key(filter_changed, test::built_catalog_file(), r.truth, r.seed), key);
  EXPECT_NE(trial_run_key(r.sc, test::built_catalog_file(), r.truth, r.seed + 1), key);
  config::Scenario faster = r.sc;
  faster.nav.star_rate_hz = 4.0;
  EXPECT_NE(trial_run_key(faster, test::built_catalog_file(), r.truth, r.seed), key);
  config::Scenario uncalibrated = r.sc;
  uncalibrated.calibration_darks = uncalibrated.calibration_flats = 0;
  EXPECT_NE(trial_run_key(uncalibrated, test::built_catalog_file(), r.truth, r.seed), key);
  config::Scenario level = r.sc;
  level.centroid = "gauss_level";
  EXPECT_NE(trial_run_key(level, test::built_catalog_file(), r.truth, r.seed), key);
  config::Scenario recalibrated = r.sc;
  recalibrated.calibration_seed = r.sc.calibration_seed + 1;
  EXPECT_NE(trial_run_key(recalibrated, test::built_catalog_file(), r.truth, r.seed), key);
  config::Scenario redrawn = r.sc;
  redrawn.noise_seed = 2;
  EXPECT_NE(trial_run_key(redrawn, test::built_catalog_file(), r.truth, r.seed), key);
}

TEST(EndToEnd, ACalibrationPerTrialIsTheTrialsOwnDraw) {
  const ShortRun& r = run();
  config::Scenario per_trial = r.sc;
  per_trial.calibration_darks = 8;  // few frames: what is tested is whose they are
  per_trial.calibration_flats = 4;
  per_trial.calibration_per_trial = true;
  const ImageLoopResources none = load_image_loop_resources(r.sensor, test::built_catalog_file(), "", per_trial);
  EXPECT_EQ(none.calibration, nullptr) << "no calibration shared by the trials";
  const std::uint64_t other_seed = nav::trial_seed(3, 1);
  ImageLoop loop(r.sensor, none, r.truth, per_trial);
  const TrialImages first = loop.run(0, r.seed), second = loop.run(1, other_seed);
  // Each trial's images are those of a run whose one calibration was drawn with that trial's calibration seed.
  config::Scenario shared = per_trial;
  shared.calibration_per_trial = false;
  shared.calibration_seed = trial_calibration_seed(per_trial, r.seed);
  EXPECT_NE(shared.calibration_seed, trial_calibration_seed(per_trial, other_seed));
  const ImageLoopResources first_calibration =
      load_image_loop_resources(r.sensor, test::built_catalog_file(), "", shared);
  ImageLoop with_first(r.sensor, first_calibration, r.truth, shared);
  const std::vector<FrameRecord> as_own = with_first.run(0, r.seed).frames,
                                 as_other = with_first.run(1, other_seed).frames;
  ASSERT_EQ(as_own.size(), first.frames.size());
  ASSERT_EQ(as_other.size(), second.frames.size());
  int moved = 0;
  for (std::size_t i = 0; i < as_own.size(); ++i) {
    EXPECT_EQ(first.frames[i].error_arcsec, as_own[i].error_arcsec) << "frame " << i;
    EXPECT_EQ(first.frames[i].status, "ok");
    // The second trial with the first trial's calibration is not the second trial: it took its own.
    moved += second.frames[i].error_arcsec != as_other[i].error_arcsec;
  }
  EXPECT_EQ(moved, static_cast<int>(as_other.size()));
  config::Scenario once = per_trial;  // the same but for the key
  once.calibration_per_trial = false;
  EXPECT_NE(trial_run_key(per_trial, test::built_catalog_file(), r.truth, r.seed),
            trial_run_key(once, test::built_catalog_file(), r.truth, r.seed));
}

TEST(EndToEnd, TrialImagesRoundTripThroughTheResumeFile) {
  const ShortRun& r = run();
  const std::string path = ::testing::TempDir() + "/trial_e2e_test.csv";
  save_trial_images(path, *r.images, "run-a");
  bool stale = true;
  const auto back = load_trial_images(path, "run-a", &stale);
  EXPECT_FALSE(stale);
  ASSERT_TRUE(back.has_value());
  ASSERT_EQ(back->epochs.size(), r.images->epochs.size());
  for (const auto& [k, ep] : r.images->epochs) {
    const auto& other = back->epochs.at(k);
    ASSERT_EQ(ep.has_value(), other.has_value());
    if (!ep) continue;
    EXPECT_LT(rotation_angle_between(ep->q_i_s, other->q_i_s), 1e-12);
    EXPECT_LT((ep->cov_s - other->cov_s).norm(), 1e-18);
    EXPECT_EQ(ep->refraction.size(), other->refraction.size());
  }
  // The file of another run (another scenario, seed or pointing) is not resumed.
  EXPECT_FALSE(load_trial_images(path, "run-b", &stale).has_value());
  EXPECT_TRUE(stale);
  // A truncated file (an interrupted write would never be renamed into place, but a hand-edited one might be) is
  // refused, not half-read.
  std::ofstream(path, std::ios::trunc) << "# starfix e2e trial images v3\n# run run-a\nE,1,0\n";
  EXPECT_FALSE(load_trial_images(path, "run-a").has_value());
}

}  // namespace
}  // namespace starfix::sim
