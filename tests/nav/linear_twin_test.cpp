// The linear twin is the consistency reference: its errors must have the covariance the filter reports. Checked on a
// small kinematic model over many seeds against a covariance-form Kalman filter's P (independent of the
// information filter), and by the mean NEES against its chi-square interval. Its exact share of trials that pass
// every 3-sigma check is checked against two closed forms (errors identical at every check, errors independent) and
// against the share counted over many seeds of the twin itself.
#include "starfix/nav/linear_twin.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "starfix/core/linalg.hpp"

namespace starfix::nav {
namespace {

// Position-velocity pairs with a spring (a gravity gradient), driven by biases; noise on velocity and angle. Position
// of axis x and all three biases of the accelerometer are measured every 10 steps.
struct SpringModel {
  Discrete d;
  StateVec sigma0;
  StateMat P0;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(4, kStates);
  Eigen::MatrixXd R = Eigen::Vector4d(25.0, 1e-8, 4e-8, 9e-8).asDiagonal();

  SpringModel() {
    StateMat F = StateMat::Zero();
    F.block<3, 3>(ix::r, ix::v).setIdentity();
    F.block<3, 3>(ix::v, ix::r) = -1e-3 * Mat3::Identity();
    F.block<3, 3>(ix::v, ix::ba) = -Mat3::Identity();
    F.block<3, 3>(ix::th, ix::bg) = Mat3::Identity();
    NoiseInput B = NoiseInput::Zero();
    B.block<3, 3>(ix::v, 3).setIdentity();
    B.block<3, 3>(ix::th, 0).setIdentity();
    Eigen::Matrix<double, 6, 1> q;
    q << Vec3::Constant(1e-10), Vec3::Constant(1e-6);
    d = discretize(F, B, q, 0.5);
    sigma0 << Vec3::Constant(50.0), Vec3::Constant(0.1), Vec3::Constant(1e-4), Vec3::Constant(1e-7),
        Vec3::Constant(5e-4), 10.0;
    P0 = sigma0.array().square().matrix().asDiagonal();
    H(0, ix::r) = 1.0;
    H.block<3, 3>(1, ix::ba).setIdentity();
  }
};

// The covariance-form Kalman filter (Joseph update): the independent reference for the twin's covariance.
struct CovarianceKf {
  StateMat P;
  void predict(const StateMat& Phi, const StateMat& Q) { P = Phi * P * Phi.transpose() + Q; }
  void update(const Eigen::MatrixXd& H, const Eigen::MatrixXd& R) {
    const Eigen::MatrixXd K = P * H.transpose() * inverse_symmetric(H * P * H.transpose() + R);
    const StateMat IKH = StateMat::Identity() - K * H;
    P = IKH * P * IKH.transpose() + K * R * K.transpose();
  }
};

TEST(LinearTwin, ErrorsHaveTheReportedCovariance) {
  const SpringModel model;
  const Discrete& d = model.d;
  const StateVec& sigma0 = model.sigma0;
  const StateMat& P0 = model.P0;
  const Eigen::MatrixXd& H = model.H;
  const Eigen::MatrixXd& R = model.R;

  CovarianceKf kf{P0};
  const int steps = 200, runs = 2000;
  for (int k = 1; k <= steps; ++k) {
    kf.predict(d.Phi, d.Qd);
    if (k % 10 == 0) kf.update(H, R);
  }

  StateMat second = StateMat::Zero();
  double nees = 0.0;
  for (int run = 0; run < runs; ++run) {
    LinearTwin twin(P0, sigma0, 1000 + static_cast<std::uint64_t>(run));
    for (int k = 1; k <= steps; ++k) {
      twin.predict(d);
      if (k % 10 == 0) {
        twin.add(H, R);
        twin.update();
      }
    }
    const StateVec e = twin.error();
    second += e * e.transpose();
    nees += e.dot(solve_symmetric(kf.P, e).col(0));
  }
  second /= runs;
  for (int i = 0; i < kStates; ++i) {
    // The sample variance of 2000 Gaussian draws is within +-4 sigma = +-4 sqrt(2/2000) = 13 % of the truth.
    EXPECT_NEAR(second(i, i) / kf.P(i, i), 1.0, 0.13) << "state " << i;
  }
  // The mean NEES of 2000 runs of 16 states: chi2(32000) / 2000, 99.9 % within 16 +- 3.3 sqrt(32 / 2000) = +-0.42.
  EXPECT_NEAR(nees / runs, 16.0, 0.42);
}

// P(|z| <= 3) for one standard normal component.
const double kWithin3 = std::erf(3.0 / std::sqrt(2.0));

TEST(LinearTwin, ExpectedShareWhenTheErrorNeverChanges) {
  // No dynamics, no noise, no measurements: the error at every check is the initial one, so the share is that of one
  // check of 15 independent components, however many checks there are.
  StateVec sigma0 = StateVec::Constant(2.0);
  const StateMat P0 = sigma0.array().square().matrix().asDiagonal();
  LinearTwin twin(P0, sigma0, 1);
  const Discrete d = discretize(StateMat::Zero(), NoiseInput::Zero(), Eigen::Matrix<double, 6, 1>::Zero(), 1.0);
  for (int k = 0; k < 30; ++k) {
    twin.predict(d);
    if (k % 10 == 9) twin.mark_check();
  }
  const int draws = 200000;
  const double expected = std::pow(kWithin3, kNavStates);  // 0.9603
  // Binomial sigma sqrt(p (1 - p) / draws) = 0.00044; 4 sigma.
  EXPECT_NEAR(twin.all_within_probability(3.0, kNavStates, draws, 7), expected, 0.0018);
  // The same with one check: nothing depends on how many identical checks there are.
  LinearTwin once(P0, sigma0, 2);
  once.mark_check();
  EXPECT_NEAR(once.all_within_probability(3.0, kNavStates, draws, 8), expected, 0.0018);
}

TEST(LinearTwin, ExpectedShareWhenTheErrorsAreIndependent) {
  // Each step multiplies the error by 100 and then measures every state with unit noise: the update keeps ~1/100 of
  // what it knew (I - K H ~ R (P-)^-1 = 1e-4, times Phi), so the 3 x 15 checks are independent to a correlation of
  // 0.01, and the share is the product of their probabilities.
  const StateVec sigma0 = StateVec::Constant(1.0);
  const StateMat P0 = StateMat::Identity();
  Discrete d;
  d.Phi = 100.0 * StateMat::Identity();
  d.Qd.setZero();
  d.Gamma.setZero();
  d.w_sigma.setZero();
  LinearTwin twin(P0, sigma0, 3);
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(kStates, kStates);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(kStates, kStates);
  for (int check = 0; check < 3; ++check) {
    twin.predict(d);
    twin.add(H, R);
    twin.update();
    twin.mark_check();
  }
  const double expected = std::pow(kWithin3, 3 * kNavStates);  // 0.8853
  // Binomial sigma 0.00071 with 200000 draws; 4 sigma.
  EXPECT_NEAR(twin.all_within_probability(3.0, kNavStates, 200000, 9), expected, 0.0029);
}

TEST(LinearTwin, ExpectedShareMatchesTheTwinsOwnCount) {
  // Between the two limits: the spring model checked every 50 steps. The share the twin computes from one run must
  // be the share of many seeded runs whose errors pass every check against the covariance-form KF's sigma.
  const SpringModel model;
  const int steps = 200, check_every = 50, runs = 4000;
  std::vector<StateVec> sd;  // the KF's sigma at the checks
  CovarianceKf kf{model.P0};
  for (int k = 1; k <= steps; ++k) {
    kf.predict(model.d.Phi, model.d.Qd);
    if (k % 10 == 0) kf.update(model.H, model.R);
    if (k % check_every == 0) sd.push_back(kf.P.diagonal().cwiseSqrt());
  }
  int passed = 0;
  double expected = 0.0;
  for (int run = 0; run < runs; ++run) {
    LinearTwin twin(model.P0, model.sigma0, 5000 + static_cast<std::uint64_t>(run));
    bool all_within = true;
    for (int k = 1; k <= steps; ++k) {
      twin.predict(model.d);
      if (k % 10 == 0) {
        twin.add(model.H, model.R);
        twin.update();
      }
      if (k % check_every == 0) {
        const StateVec e = twin.error();
        for (int j = 0; j < kNavStates; ++j) all_within &= std::abs(e(j)) <= 3.0 * sd[k / check_every - 1](j);
        if (run == 0) twin.mark_check();
      }
    }
    passed += all_within ? 1 : 0;
    if (run == 0) expected = twin.all_within_probability(3.0, kNavStates, 200000, 11);
  }
  // Neither limit: the checks are neither identical (0.9603) nor independent (0.9973^60 = 0.850).
  EXPECT_GT(expected, 0.86);
  EXPECT_LT(expected, 0.95);
  // The counted share of 4000 runs: binomial sigma ~0.005; 4 sigma.
  const double share = static_cast<double>(passed) / runs;
  EXPECT_NEAR(share, expected, 4.0 * std::sqrt(expected * (1.0 - expected) / runs)) << "expected " << expected;
}

}  // namespace
}  // namespace starfix::nav
