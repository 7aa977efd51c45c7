#include "starfix/nav/measurements.hpp"

#include <cmath>

#include "starfix/nav/imu.hpp"

namespace starfix::nav {

Measurement constraint_measurement(const NavSolution& nav, const Vec3& dv_sum_b, std::size_t n, double dt,
                                   const ConstraintNoise& noise) {
  Measurement m;
  m.H = Eigen::MatrixXd::Zero(3, kStates);
  m.H.block<3, 3>(0, ix::ba).setIdentity();
  m.z = nav.b_a - dv_sum_b / (static_cast<double>(n) * dt);
  const double var =
      std::pow(noise.vrw_mps_rt_s, 2) / noise.interval_s + std::pow(noise.extra_sigma_ug * 1e-6 * kStandardGravity, 2);
  m.R = Mat3::Identity() * var;
  return m;
}

Measurement attitude_measurement(const NavSolution& nav, const Quat& q_i_s, const Mat3& cov_s, const Mat3& C_b_s) {
  const Mat3 C_i_s = q_i_s.normalized().toRotationMatrix();
  const Mat3 C_i_b_meas = C_i_s * C_b_s.transpose();
  Measurement m;
  m.z = -rotvec_from_dcm(nav.C_i_b * C_i_b_meas.transpose());
  m.H = Eigen::MatrixXd::Zero(3, kStates);
  m.H.block<3, 3>(0, ix::th).setIdentity();
  m.R = C_i_s * cov_s * C_i_s.transpose();
  return m;
}

std::optional<RefractionFused> refraction_measurement(const NavSolution& nav, const Mat3& C_e_i, const Mat3& C_b_s,
                                                      const RefractionObservation& given, const HeightModel& model,
                                                      const RefractionSettings& s) {
  const Mat3 C_i_s_hat = nav.C_i_b * C_b_s;
  const bool from_sensor = given.has_sensor_direction;
  const double R_meas =
      from_sensor ? refraction_angle(nav.r_i, given.u_star_i, C_i_s_hat * given.u_obs_s) : given.refraction_rad;
  const double sigma_R = from_sensor ? given.sigma_centroid_rad : given.sigma_rad;
  const RefractionPrediction pred = predict_refraction(nav.r_i, C_e_i, given.u_star_i, model, nav.h_bias_m, R_meas);
  if (!pred.valid || !(pred.h_g_model_m >= s.min_height_m && pred.h_g_model_m <= s.max_height_m)) return std::nullopt;
  RefractionFused out;
  out.R_measured_rad = R_meas;
  out.prediction = pred;
  Measurement& m = out.m;
  // z = R_measured - R_predicted; with the error state x^ - x, H = -dR_predicted/dx, plus the SINS attitude's share
  // when R is formed from the sensor-frame direction.
  m.H = Eigen::MatrixXd::Zero(1, kStates);
  m.H.block<1, 3>(0, ix::r) = -pred.dR_dr;
  if (s.bias_state) m.H(0, ix::hb) = -pred.dR_dbias;
  if (from_sensor) {
    // C^ <- exp(-[s x]) C^ adds s to the attitude error.
    constexpr double step = 1e-7;
    for (int j = 0; j < 3; ++j) {
      const Mat3 C_turned = dcm_from_rotvec(-step * Vec3::Unit(j)) * C_i_s_hat;
      m.H(0, ix::th + j) = (refraction_angle(nav.r_i, given.u_star_i, C_turned * given.u_obs_s) - R_meas) / step;
    }
  }
  double var = sigma_R * sigma_R + std::pow(s.model_sigma_m / pred.df_dR_m, 2);
  if (given.common_fraction > 0.0 && s.frames_in_window) {
    // The common part, weighed by the frames of this star the window will fuse: predicted from the rate of its
    // straight-line tangent height, d|rho|/dt = rho^ . v with rho = r - (r . u) u.
    const Vec3& u = given.u_star_i;
    const Vec3 rho = nav.r_i - nav.r_i.dot(u) * u;
    const int frames = s.frames_in_window(pred.h_g_model_m, rho.normalized().dot(nav.v_i));
    const double sigma_c = given.sigma_centroid_rad > 0.0 ? given.sigma_centroid_rad : sigma_R;
    var += frames * std::pow(given.common_fraction * sigma_c, 2);
  }
  m.R = Eigen::MatrixXd::Constant(1, 1, var);
  m.z = Eigen::VectorXd::Constant(1, R_meas - pred.R_rad);
  return out;
}

}  // namespace starfix::nav
