#include "starfix/starid/attitude.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "starfix/core/units.hpp"

namespace starfix::starid {
namespace {

Quat random_quat(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Quat(n(rng), n(rng), n(rng), n(rng)).normalized();
}

// Star directions inside a 12 deg field around the sensor boresight, resolved in i.
std::vector<VectorPair> field_pairs(const Mat3& C_s_i, int n, double noise_rad, double weight, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  std::normal_distribution<double> g(0.0, noise_rad);
  std::vector<VectorPair> pairs;
  for (int k = 0; k < n; ++k) {
    const Vec3 b = Vec3(u(rng), u(rng), 1.0).normalized();
    const Vec3 b_noisy = (b + Vec3(g(rng), g(rng), g(rng))).normalized();
    pairs.push_back({b_noisy, C_s_i.transpose() * b, weight});
  }
  return pairs;
}

TEST(Attitude, QuestAgreesWithSvdOverAllAttitudes) {
  std::mt19937_64 rng(71);
  for (int trial = 0; trial < 2000; ++trial) {
    const Mat3 C = random_quat(rng).toRotationMatrix();
    // Realistic weights (1/sigma^2 for 1" errors: 4e10) and unit weights.
    const double w = trial % 2 ? 1.0 / std::pow(1.0 * kArcsec, 2) : 1.0;
    const auto pairs = field_pairs(C, 4 + trial % 30, 1.0 * kArcsec, w, rng);
    const Mat3 Cq = quest(pairs), Cs = svd_attitude(pairs);
    ASSERT_LT(rotvec_from_dcm(Cq * Cs.transpose()).norm(), 1e-3 * kArcsec) << "trial " << trial;
    ASSERT_LT(rotvec_from_dcm(Cs * C.transpose()).norm(), 60.0 * kArcsec);  // roll of a narrow field is weak
  }
}

TEST(Attitude, QuestNear180Degrees) {
  std::mt19937_64 rng(72);
  for (const Vec3& axis : std::vector<Vec3>{Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), Vec3(1, 1, 1).normalized()}) {
    for (double angle : {M_PI - 1e-6, M_PI, M_PI - 0.1}) {
      const Mat3 C = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      const auto pairs = field_pairs(C, 10, 0.0, 1.0, rng);
      EXPECT_LT(rotvec_from_dcm(quest(pairs) * C.transpose()).norm(), 1e-9);
    }
  }
}

TEST(Attitude, RefinementConvergesAndCovarianceMatchesMonteCarlo) {
  const CameraModel cam(CameraConfig{});
  std::mt19937_64 rng(73);
  std::uniform_real_distribution<double> px(20.0, 1000.0);
  const double sigma_px = 0.1;
  std::normal_distribution<double> g(0.0, sigma_px);
  const Mat3 C_true = random_quat(rng).toRotationMatrix();
  std::vector<Pixel> truth_px;
  for (int k = 0; k < 25; ++k) truth_px.push_back({px(rng), px(rng)});
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  double nees = 0.0;
  const int trials = 2000;
  Eigen::Matrix3d P_mean = Eigen::Matrix3d::Zero();
  for (int t = 0; t < trials; ++t) {
    std::vector<StarMatch> m;
    for (const Pixel& p : truth_px) {
      StarMatch s;
      s.p = {p.x + g(rng), p.y + g(rng)};
      s.cov_px = Eigen::Matrix2d::Identity() * sigma_px * sigma_px;
      s.r_i = C_true.transpose() * cam.unproject(p);
      m.push_back(s);
    }
    // Start 200" away: Gauss-Newton must bring it back.
    const Mat3 start = dcm_from_rotvec(Vec3(100, -150, 60) * kArcsec) * C_true;
    const AttitudeEstimate e = refine_attitude(m, cam, start);
    // C_true = exp(-[theta x]) C_est.
    const Vec3 theta = -rotvec_from_dcm(C_true * e.C_s_i.transpose());
    scatter += theta * theta.transpose();
    nees += theta.dot(e.P.inverse() * theta);
    P_mean += e.P;
    ASSERT_LT(theta.norm(), 80.0 * kArcsec);  // 6 sigma of roll: converged, not stuck at the 200" start
  }
  scatter /= trials;
  P_mean /= trials;
  EXPECT_NEAR(nees / trials, 3.0, 0.2);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(scatter(k, k) / P_mean(k, k), 1.0, 0.1) << k;
  // Roll is the weak axis: several times the cross-boresight error.
  EXPECT_GT(P_mean(2, 2), 4.0 * P_mean(0, 0));
}

}  // namespace
}  // namespace starfix::starid
