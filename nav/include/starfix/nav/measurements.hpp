#pragma once
// The filter's three measurements as pure functions of the navigation state: each returns the linearised
// observation {H, R, z} of the error state x = x^ - x_true (z = H x + v, v ~ N(0, R)), as the information
// filter fuses it. docs/nav.md derives each.
#include <Eigen/Core>
#include <functional>
#include <optional>

#include "starfix/nav/error_model.hpp"
#include "starfix/nav/refraction_height.hpp"
#include "starfix/nav/sins.hpp"

namespace starfix::nav {

struct Measurement {
  Eigen::MatrixXd H;  // rows x kStates
  Eigen::MatrixXd R;
  Eigen::VectorXd z;
};

// The weightlessness constraint: in free flight the accelerometer reads its bias alone, so over n IMU samples of
// dt the mean specific force dv_sum_b / (n dt) observes b_a: z = b_a^ - dv_sum_b / (n dt), H = [0 0 0 0 I 0].
// R: the velocity random walk averaged over the interval plus an allowance for unmodelled forces.
struct ConstraintNoise {
  double vrw_mps_rt_s = 0.0;  // velocity random walk (m/s/sqrt(s))
  double interval_s = 0.1;
  double extra_sigma_ug = 0.0;
};
Measurement constraint_measurement(const NavSolution& nav, const Vec3& dv_sum_b, std::size_t n, double dt,
                                   const ConstraintNoise& noise);

// The star sensor's attitude q_i_s (covariance cov_s in the sensor frame) through the mounting C_b_s:
// z = -rotvec(C^_i_b C_i_b,meas^T), H = [0 0 I 0 0 0], R = C_i_s cov_s C_i_s^T.
Measurement attitude_measurement(const NavSolution& nav, const Quat& q_i_s, const Mat3& cov_s, const Mat3& C_b_s);

// A refraction star: z = R_measured - R_predicted(x^), H = -dR_predicted/dx (position, and the model bias when it
// is a state) plus, when R is formed from the sensor-frame direction with the SINS attitude, dR_measured/dtheta.
// R = sigma_R^2 + (model sigma / f')^2 + common part. Empty when the prediction fails or its tangent height is
// outside [min_height_m, max_height_m].
struct RefractionSettings {
  double min_height_m = 20e3, max_height_m = 50e3;
  double model_sigma_m = 0.0;  // of the apparent-height model
  bool bias_state = false;
  // The frames of this star the window will fuse, from its predicted tangent height and its rate (m/s); weighs the
  // common part of the error (RefractionObservation::common_fraction).
  std::function<int(double h_m, double h_rate_mps)> frames_in_window;
};
struct RefractionFused {
  Measurement m;
  double R_measured_rad = 0.0;
  RefractionPrediction prediction;
};
std::optional<RefractionFused> refraction_measurement(const NavSolution& nav, const Mat3& C_e_i, const Mat3& C_b_s,
                                                      const RefractionObservation& given, const HeightModel& model,
                                                      const RefractionSettings& s);

}  // namespace starfix::nav
