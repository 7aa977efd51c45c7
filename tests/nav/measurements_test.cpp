// The filter's measurements against independent references: each H is the numeric Jacobian of its own z with
// respect to the estimated state (x = x^ - x_true, so dz/dx^ = H), z vanishes at the truth, and R has its closed form.
#include "starfix/nav/measurements.hpp"

#include <gtest/gtest.h>

#include "starfix/core/earth.hpp"
#include "starfix/core/limb.hpp"
#include "starfix/core/units.hpp"
#include "starfix/nav/imu.hpp"

namespace starfix::nav {
namespace {

NavSolution some_state() {
  NavSolution nav;
  nav.r_i = Vec3(0.2, 0.5, 0.84).normalized() * (wgs84::kA + 1.2e6);
  nav.v_i = Vec3(-3000.0, 5000.0, 1000.0);
  nav.C_i_b = dcm_from_rotvec(Vec3(0.3, -0.7, 1.1));
  nav.b_a = Vec3(2e-4, -1e-4, 3e-4);
  return nav;
}

TEST(ConstraintMeasurement, ObservesTheAccelerometerBias) {
  const NavSolution nav = some_state();
  const Vec3 b_true(1e-4, 1e-4, -2e-4);
  const std::size_t n = 20;
  const double dt = 0.005;
  const ConstraintNoise noise{1e-4, 0.1, 50.0};
  // In free flight the accelerometer integrates its true bias only.
  const Measurement m = constraint_measurement(nav, b_true * (n * dt), n, dt, noise);
  ASSERT_EQ(m.H.rows(), 3);
  ASSERT_EQ(m.H.cols(), kStates);
  StateVec x = StateVec::Zero();
  x.segment<3>(ix::ba) = nav.b_a - b_true;
  EXPECT_LT((m.z - m.H * x).norm(), 1e-15);
  const double var = 1e-8 / 0.1 + std::pow(50e-6 * kStandardGravity, 2);
  EXPECT_NEAR(m.R(0, 0), var, 1e-18);
  EXPECT_EQ(m.R(0, 1), 0.0);
}

TEST(AttitudeMeasurement, HIsTheJacobianOfZ) {
  const NavSolution truth = some_state();
  const Mat3 C_b_s = dcm_from_rotvec(Vec3(0.0, 0.4, -0.2));
  const Quat q_i_s(truth.C_i_b * C_b_s);
  Mat3 cov_s = Mat3::Zero();
  cov_s.diagonal() << 1.0, 1.0, 64.0;
  cov_s *= kArcsec * kArcsec;
  const Measurement m0 = attitude_measurement(truth, q_i_s, cov_s, C_b_s);
  EXPECT_LT(m0.z.norm(), 1e-12);
  // R is the sensor covariance in inertial axes: its trace is preserved.
  EXPECT_NEAR(m0.R.trace(), cov_s.trace(), 1e-20);
  const double eps = 1e-6;
  for (int j = 0; j < 3; ++j) {
    NavSolution est = truth;
    est.C_i_b = dcm_from_rotvec(-eps * Vec3::Unit(j)) * truth.C_i_b;  // attitude error +eps about axis j
    const Measurement m = attitude_measurement(est, q_i_s, cov_s, C_b_s);
    const Eigen::VectorXd numeric = m.z / eps;
    EXPECT_LT((numeric - m0.H.col(ix::th + j)).norm(), 1e-6) << "axis " << j;
  }
  // A 20" error is seen as 20" (small-angle linearisation).
  NavSolution est = truth;
  const Vec3 theta = Vec3(12.0, -15.0, 4.0) * kArcsec;
  est.C_i_b = dcm_from_rotvec(-theta) * truth.C_i_b;
  EXPECT_LT((attitude_measurement(est, q_i_s, cov_s, C_b_s).z - theta).norm(), 1e-9 * theta.norm());
}

struct Limb {
  NavSolution truth;
  Mat3 C_e_i, C_b_s;
  RefractionObservation obs;
  FittedHeightModel model;
};

// A star grazing ~30 km, seen through the sensor at the R the estimator's model predicts at the truth.
Limb limb() {
  Limb s;
  s.truth = some_state();
  s.C_e_i = dcm_from_rotvec(Vec3(0.0, 0.0, 0.3));
  s.C_b_s = dcm_from_rotvec(Vec3(0.1, 0.2, 0.3));
  const Vec3 up = s.truth.r_i.normalized(), side = up.unitOrthogonal();
  auto dir = [&](double dip) { return Vec3(std::cos(dip) * side - std::sin(dip) * up); };
  double lo = 0.0, hi = 0.8;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (tangent_point(s.truth.r_i, dir(mid), s.C_e_i).height_m > 30e3 ? lo : hi) = mid;
  }
  s.obs.u_star_i = dir(0.5 * (lo + hi));
  const RefractionPrediction p = predict_refraction(s.truth.r_i, s.C_e_i, s.obs.u_star_i, s.model, 0.0);
  EXPECT_TRUE(p.valid);
  const Mat3 C_i_s = s.truth.C_i_b * s.C_b_s;
  s.obs.has_sensor_direction = true;
  s.obs.u_obs_s = C_i_s.transpose() * raised_direction(s.truth.r_i, s.obs.u_star_i, p.R_rad);
  s.obs.sigma_centroid_rad = 1.0 * kArcsec;
  return s;
}

TEST(RefractionMeasurement, VanishesAtTheTruthAndHIsTheJacobianOfZ) {
  const Limb s = limb();
  RefractionSettings rs;
  rs.model_sigma_m = 100.0;
  rs.bias_state = true;
  const auto m0 = refraction_measurement(s.truth, s.C_e_i, s.C_b_s, s.obs, s.model, rs);
  ASSERT_TRUE(m0.has_value());
  EXPECT_NEAR(m0->m.z(0), 0.0, 1e-9 * m0->R_measured_rad);
  EXPECT_NEAR(m0->m.R(0, 0), std::pow(kArcsec, 2) + std::pow(100.0 / m0->prediction.df_dR_m, 2), 1e-24);
  const Eigen::RowVectorXd H = m0->m.H.row(0);
  auto z_at = [&](const NavSolution& est) {
    const auto m = refraction_measurement(est, s.C_e_i, s.C_b_s, s.obs, s.model, rs);
    EXPECT_TRUE(m.has_value());
    return m ? m->m.z(0) : 0.0;
  };
  // Position (central differences over 10 m). H leaves out dR_measured/dr, the turn of the vertical plane with
  // the observer: ~R / |r| against dR/dh ~ R / H (H ~ 6.4 km), a part in 1e3.
  for (int j = 0; j < 3; ++j) {
    NavSolution a = s.truth, b = s.truth;
    a.r_i(j) += 10.0;
    b.r_i(j) -= 10.0;
    const double numeric = (z_at(a) - z_at(b)) / 20.0;
    EXPECT_NEAR(numeric, H(ix::r + j), 3e-3 * H.segment<3>(ix::r).norm()) << "r axis " << j;
  }
  // Attitude (the sensor-frame direction turned with the SINS attitude).
  for (int j = 0; j < 3; ++j) {
    NavSolution a = s.truth, b = s.truth;
    a.C_i_b = dcm_from_rotvec(-1e-6 * Vec3::Unit(j)) * s.truth.C_i_b;
    b.C_i_b = dcm_from_rotvec(1e-6 * Vec3::Unit(j)) * s.truth.C_i_b;
    const double numeric = (z_at(a) - z_at(b)) / 2e-6;
    EXPECT_NEAR(numeric, H(ix::th + j), 1e-3 * std::max(1.0, H.segment<3>(ix::th).norm())) << "theta axis " << j;
  }
  // The model bias.
  NavSolution a = s.truth, b = s.truth;
  a.h_bias_m += 5.0;
  b.h_bias_m -= 5.0;
  EXPECT_NEAR((z_at(a) - z_at(b)) / 10.0, H(ix::hb), 1e-3 * std::abs(H(ix::hb)));
  EXPECT_NE(H(ix::hb), 0.0);
  // Nothing else is observed.
  for (int j : {ix::v, ix::v + 1, ix::v + 2, ix::bg, ix::ba}) EXPECT_EQ(H(j), 0.0);
}

TEST(RefractionMeasurement, OutsideTheBandIsNotAMeasurement) {
  const Limb s = limb();
  RefractionSettings rs;
  rs.min_height_m = 35e3;  // the star grazes ~30 km
  EXPECT_FALSE(refraction_measurement(s.truth, s.C_e_i, s.C_b_s, s.obs, s.model, rs).has_value());
}

TEST(RefractionMeasurement, CommonPartIsWeighedByTheFramesFused) {
  Limb s = limb();
  s.obs.common_fraction = 0.2;
  RefractionSettings rs;
  const double var0 = refraction_measurement(s.truth, s.C_e_i, s.C_b_s, s.obs, s.model, rs)->m.R(0, 0);
  rs.frames_in_window = [](double, double) { return 50; };
  const double var = refraction_measurement(s.truth, s.C_e_i, s.C_b_s, s.obs, s.model, rs)->m.R(0, 0);
  EXPECT_NEAR(var - var0, 50 * std::pow(0.2 * kArcsec, 2), 1e-6 * var0);
}

}  // namespace
}  // namespace starfix::nav
