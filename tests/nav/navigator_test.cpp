// The navigator end to end on the paper's trajectory: the virtual constraint alone estimates a known accelerometer
// bias; an injected bad star-sensor attitude is gated out; a short Monte Carlo is consistent (NEES).
#include "starfix/nav/navigator.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <tuple>

#include "starfix/core/units.hpp"
#include "starfix/core/work_queue.hpp"
#include "starfix/nav/information_filter.hpp"
#include "support/paper_trajectory.hpp"

namespace starfix::nav {
namespace {

const Trajectory& truth() {
  return test_support::paper_trajectory();
}

NavConfig config() {
  NavConfig c;
  c.initial = {53.7, 0.02, 18.7};  // assets/scenarios/default.yaml
  return c;
}

TEST(Navigator, VirtualConstraintAloneEstimatesTheAccelerometerBias) {
  const NavConfig cfg = config();
  const TrialResult r = run_trial(truth(), cfg, Case::sins, true, 7, {});
  // Free flight 180-2700 s with 5 ug/sqrt(Hz): the bias is known to ~5 ug / sqrt(2520) ~ 0.1 ug per axis.
  const Vec3 e_ba = r.error_final.segment<3>(ix::ba);
  const double ug = 1e-6 * kStandardGravity;
  const StateVec sd = r.sigma.back();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(sd(ix::ba + i), 0.2 * ug) << "axis " << i;
    EXPECT_LT(std::abs(e_ba(i)), 4.0 * sd(ix::ba + i)) << "axis " << i;
  }
  EXPECT_GT(r.constraint.fused, 2400);
}

TEST(Navigator, GatingRejectsAnInjectedBadAttitude) {
  const NavConfig cfg = config();
  int calls = 0;
  StarSensorSource source = [&](const TruthSample& t, const NavSolution&, std::size_t) -> std::optional<StarEpoch> {
    StarEpoch ep;
    ep.attitude_valid = true;
    const Mat3 C_i_s = t.q_i_b.toRotationMatrix() * truth().C_b_s;
    // Perfect attitudes with a 1" covariance, except one that is 10' off about the boresight.
    const Vec3 d = ++calls == 30 ? Vec3(0.0, 0.0, 600.0 * kArcsec) : Vec3::Zero();
    ep.q_i_s = quat_from_dcm(C_i_s * dcm_from_rotvec(d));
    ep.cov_s = Mat3::Identity() * kArcsec * kArcsec;
    return ep;
  };
  const TrialResult r = run_trial(truth(), cfg, Case::cns, true, 3, source);
  EXPECT_EQ(r.attitude.rejected, 1);
  EXPECT_EQ(r.attitude.fused, calls - 1);
  EXPECT_LT(r.error_final.segment<3>(ix::th).norm(), 2.0 * kArcsec);
}

TEST(Navigator, ShortMonteCarloIsConsistent) {
  // Twelve constrained SINS/CNS trials with perfect-model measurements: the mean NEES of 15 states lies in its
  // 99 % interval, and the constraint improves the position against the unconstrained run of the same trials.
  const NavConfig cfg = config();
  SourceFactory factory = [](std::uint64_t seed) -> StarSensorSource {
    auto rng = std::make_shared<std::mt19937_64>(seed);
    return [rng](const TruthSample& t, const NavSolution&, std::size_t) -> std::optional<StarEpoch> {
      std::normal_distribution<double> n;
      const Vec3 sd(0.3 * kArcsec, 0.3 * kArcsec, 3.9 * kArcsec);
      StarEpoch ep;
      ep.attitude_valid = true;
      ep.q_i_s = quat_from_dcm(t.q_i_b.toRotationMatrix() * truth().C_b_s *
                               dcm_from_rotvec(Vec3(sd.x() * n(*rng), sd.y() * n(*rng), sd.z() * n(*rng))));
      ep.cov_s = sd.array().square().matrix().asDiagonal();
      return ep;
    };
  };
  const int trials = 12;
  // Both rows on one queue; each trial is the one run_trial makes from its row and seed.
  const std::vector<MonteCarloResult> rows = run_monte_carlo_rows(
      truth(), {{cfg, Case::cns, true, factory}, {cfg, Case::cns, false, factory}}, trials, 5, *make_thread_queue(2));
  ASSERT_EQ(rows.size(), 2u);
  const MonteCarloResult &on = rows[0], &off = rows[1];
  EXPECT_TRUE(on.constraint);
  EXPECT_FALSE(off.constraint);
  for (auto [row, con, i] : {std::tuple{&on, true, 3}, std::tuple{&off, false, 7}}) {
    const std::uint64_t s = trial_seed(5, i);
    EXPECT_EQ(row->nees_final[i], run_trial(truth(), cfg, Case::cns, con, s, factory(s)).nees_final) << "trial " << i;
  }
  for (const auto* mc : {&on, &off}) {
    double mean = 0.0;
    for (double x : mc->nees_final) mean += x / trials;
    EXPECT_GT(mean, chi2_quantile(0.005, kNavStates * trials) / trials);
    EXPECT_LT(mean, chi2_quantile(0.995, kNavStates * trials) / trials);
    EXPECT_LT(mc->att_rmse_rad.back(), 1.5 * kArcsec);
    // Each trial's end state, kept per trial, folds into the row's end-time RMSE and mean 3 sigma.
    ASSERT_EQ(mc->error_final.size(), static_cast<std::size_t>(trials));
    double pos2 = 0.0, vel3 = 0.0;
    for (int i = 0; i < trials; ++i) {
      pos2 += mc->error_final[i].segment<3>(ix::r).squaredNorm() / trials;
      vel3 += 3.0 * mc->sigma_final[i].segment<3>(ix::v).norm() / trials;
    }
    EXPECT_NEAR(std::sqrt(pos2), mc->pos_rmse_m.back(), 1e-9 * mc->pos_rmse_m.back());
    EXPECT_NEAR(vel3, mc->vel_sigma3_mps.back(), 1e-9 * vel3);
  }
  EXPECT_LT(on.pos_rmse_m.back(), 0.6 * off.pos_rmse_m.back());
}

TEST(Navigator, FramesInBandFollowTheTangentHeight) {
  // A window of 101 epochs at 10 Hz from t0 = 0; the star is at 30 km at t = 5 s, sinking at 2 km/s: inside 25-45 km
  // while t - 5 is in [-7.5, 2.5] s, i.e. t_j in [0, 7.5] s, j = 0..75.
  EXPECT_EQ(frames_in_band(30e3, -2e3, 5.0, 0.0, 10.0, 101, 25e3, 45e3), 76);
  // Rising at 2 km/s: t - 5 in [-2.5, 7.5] s, t_j in [2.5, 10] s, j = 25..100.
  EXPECT_EQ(frames_in_band(30e3, 2e3, 5.0, 0.0, 10.0, 101, 25e3, 45e3), 76);
  // A steady star is in every frame; one outside the band counts as the present frame only.
  EXPECT_EQ(frames_in_band(30e3, 0.0, 5.0, 0.0, 10.0, 101, 25e3, 45e3), 101);
  EXPECT_EQ(frames_in_band(50e3, 0.0, 5.0, 0.0, 10.0, 101, 25e3, 45e3), 1);
}

}  // namespace
}  // namespace starfix::nav
