// The information filter against a covariance-form Kalman filter on the same data (equal to rounding), the
// chi-square quantiles against tabulated values, and the gate.
#include "starfix/nav/information_filter.hpp"

#include <gtest/gtest.h>

#include <random>

#include "starfix/core/linalg.hpp"

namespace starfix::nav {
namespace {

TEST(ChiSquare, QuantilesMatchTables) {
  // Standard tables (e.g. NIST/SEMATECH e-Handbook, upper critical values).
  EXPECT_NEAR(chi2_quantile(0.95, 1), 3.841, 1e-3);
  EXPECT_NEAR(chi2_quantile(0.999, 1), 10.828, 1e-3);
  EXPECT_NEAR(chi2_quantile(0.95, 3), 7.815, 1e-3);
  EXPECT_NEAR(chi2_quantile(0.999, 3), 16.266, 1e-3);
  EXPECT_NEAR(chi2_quantile(0.025, 15), 6.262, 1e-3);
  EXPECT_NEAR(chi2_quantile(0.975, 15), 27.488, 1e-3);
  EXPECT_NEAR(chi2_quantile(0.5, 1500), 1499.33, 0.01);  // ~ k - 2/3 for large k
}

// A textbook covariance-form Kalman filter (Joseph update, sequential sources), the independent reference.
struct CovarianceKf {
  StateMat P;
  StateVec x = StateVec::Zero();
  void predict(const StateMat& Phi, const StateMat& Q) {
    x = Phi * x;
    P = Phi * P * Phi.transpose() + Q;
  }
  void update(const Eigen::MatrixXd& H, const Eigen::MatrixXd& R, const Eigen::VectorXd& z) {
    const Eigen::MatrixXd S = H * P * H.transpose() + R;
    const Eigen::MatrixXd K = P * H.transpose() * inverse_symmetric(S);
    x += K * (z - H * x);
    const StateMat IKH = StateMat::Identity() - K * H;
    P = IKH * P * IKH.transpose() + K * R * K.transpose();
  }
};

TEST(InformationFilter, EqualsACovarianceKalmanFilterOnTheSameData) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n;
  // Physical scales as in the navigator: m, m/s, rad, rad/s, m/s^2, m.
  StateVec sigma0;
  sigma0 << Vec3::Constant(80.0), Vec3::Constant(0.05), Vec3::Constant(1e-4), Vec3::Constant(5e-8),
      Vec3::Constant(5e-4), 150.0;
  const StateMat P0 = sigma0.array().square().matrix().asDiagonal();
  InformationFilter inf(P0, sigma0);
  CovarianceKf kf{P0};
  StateVec x_inf = StateVec::Zero();  // the information filter's running estimate (it resets to zero on update)
  for (int epoch = 0; epoch < 200; ++epoch) {
    StateMat F = StateMat::Zero();
    F.block<3, 3>(ix::r, ix::v).setIdentity();
    F.block<3, 3>(ix::v, ix::r) = 1.5e-6 * Mat3::Identity();
    F.block<3, 3>(ix::v, ix::th) = skew(Vec3(20.0 * n(rng), 20.0 * n(rng), 20.0 * n(rng)));
    F.block<3, 3>(ix::v, ix::ba) = -Mat3::Identity();
    F.block<3, 3>(ix::th, ix::bg).setIdentity();
    const StateMat Phi = StateMat::Identity() + 0.1 * F;
    StateMat Q = StateMat::Zero();
    Q.block<3, 3>(ix::v, ix::v) = 1e-8 * Mat3::Identity();
    Q.block<3, 3>(ix::th, ix::th) = 1e-14 * Mat3::Identity();
    inf.predict(Phi, Q);
    kf.predict(Phi, Q);
    x_inf = Phi * x_inf;
    // Sources present at this epoch: attitude every 5th, the accelerometer constraint every 2nd, a height every 7th.
    std::vector<std::tuple<Eigen::MatrixXd, Eigen::MatrixXd, Eigen::VectorXd>> sources;
    if (epoch % 5 == 0) {
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, kStates);
      H.block<3, 3>(0, ix::th).setIdentity();
      sources.emplace_back(H, 1e-11 * Eigen::MatrixXd::Identity(3, 3),
                           Eigen::Vector3d(3e-6 * n(rng), 3e-6 * n(rng), 2e-5 * n(rng)));
    }
    if (epoch % 2 == 0) {
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, kStates);
      H.block<3, 3>(0, ix::ba).setIdentity();
      sources.emplace_back(H, 2.4e-9 * Eigen::MatrixXd::Identity(3, 3),
                           Eigen::Vector3d(5e-4 * n(rng), 5e-4 * n(rng), 5e-4 * n(rng)));
    }
    if (epoch % 7 == 0) {
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(1, kStates);
      H.block<1, 3>(0, ix::r) = Eigen::RowVector3d(0.3, 0.5, 0.81).normalized();
      H(0, ix::hb) = -1.0;
      sources.emplace_back(H, Eigen::MatrixXd::Constant(1, 1, 1e4), Eigen::VectorXd::Constant(1, 80.0 * n(rng)));
    }
    if (sources.empty()) continue;
    for (const auto& [H, R, z] : sources) {
      // The information filter works on the error relative to its own fed-back estimate: shift z accordingly.
      const Eigen::VectorXd z_rel = z - H * x_inf;
      EXPECT_TRUE(inf.add(H, R, z_rel, 0.0).accepted);
      kf.update(H, R, z);
    }
    x_inf += inf.update_and_reset();
    const StateMat P_inf = inf.covariance();
    for (int i = 0; i < kStates; ++i) {
      EXPECT_NEAR(x_inf(i), kf.x(i), 1e-7 * sigma0(i)) << "epoch " << epoch << " state " << i;
      for (int j = 0; j < kStates; ++j)
        EXPECT_NEAR(P_inf(i, j), kf.P(i, j), 1e-7 * sigma0(i) * sigma0(j))
            << "epoch " << epoch << " P " << i << "," << j;
    }
  }
}

TEST(InformationFilter, GateRejectsAnOutlierAndCountsNothingIntoTheState) {
  StateVec sigma0 = StateVec::Ones();
  InformationFilter f(StateMat::Identity(), sigma0);
  f.predict(StateMat::Identity(), StateMat::Zero());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(1, kStates);
  H(0, 0) = 1.0;
  const double gate = chi2_quantile(0.9999, 1);
  const auto bad = f.add(H, Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::VectorXd::Constant(1, 50.0), gate);
  EXPECT_FALSE(bad.accepted);
  EXPECT_NEAR(bad.d2, 50.0 * 50.0 / 2.0, 1e-9);  // S = P + R = 2
  EXPECT_FALSE(f.pending());
  const auto good = f.add(H, Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::VectorXd::Constant(1, 1.0), gate);
  EXPECT_TRUE(good.accepted);
  const StateVec x = f.update_and_reset();
  EXPECT_NEAR(x(0), 0.5, 1e-12);  // the good measurement alone: P / (P + R) z
  EXPECT_NEAR(f.covariance()(0, 0), 0.5, 1e-12);
}

}  // namespace
}  // namespace starfix::nav
