// The linear twin is the consistency reference: its errors must have the covariance the filter reports. Checked on a
// small kinematic model over many seeds against a covariance-form Kalman filter's P (independent of the
// information filter), and by the mean NEES against its chi-square interval.
#include "starfix/nav/linear_twin.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace starfix::nav {
namespace {

TEST(LinearTwin, ErrorsHaveTheReportedCovariance) {
  // Position-velocity pairs with a spring (a gravity gradient), driven by biases; noise on velocity and angle.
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
  const double dt = 0.5;
  const Discrete d = discretize(F, B, q, dt);

  StateVec sigma0;
  sigma0 << Vec3::Constant(50.0), Vec3::Constant(0.1), Vec3::Constant(1e-4), Vec3::Constant(1e-7),
      Vec3::Constant(5e-4), 10.0;
  const StateMat P0 = sigma0.array().square().matrix().asDiagonal();
  // Position of axis x and all three biases of the accelerometer are measured every 10 steps.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(4, kStates);
  H(0, ix::r) = 1.0;
  H.block<3, 3>(1, ix::ba).setIdentity();
  const Eigen::MatrixXd R = Eigen::Vector4d(25.0, 1e-8, 4e-8, 9e-8).asDiagonal();

  struct {
    StateMat P;
    void predict(const StateMat& Phi, const StateMat& Q) { P = Phi * P * Phi.transpose() + Q; }
    void update(const Eigen::MatrixXd& H, const Eigen::MatrixXd& R) {
      const Eigen::MatrixXd K = P * H.transpose() * (H * P * H.transpose() + R).inverse();
      const StateMat IKH = StateMat::Identity() - K * H;
      P = IKH * P * IKH.transpose() + K * R * K.transpose();
    }
  } kf{P0};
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
    nees += e.dot(kf.P.ldlt().solve(e));
  }
  second /= runs;
  for (int i = 0; i < kStates; ++i) {
    // The sample variance of 2000 Gaussian draws is within +-4 sigma = +-4 sqrt(2/2000) = 13 % of the truth.
    EXPECT_NEAR(second(i, i) / kf.P(i, i), 1.0, 0.13) << "state " << i;
  }
  // The mean NEES of 2000 runs of 16 states: chi2(32000) / 2000, 99.9 % within 16 +- 3.3 sqrt(32 / 2000) = +-0.42.
  EXPECT_NEAR(nees / runs, 16.0, 0.42);
}

}  // namespace
}  // namespace starfix::nav
