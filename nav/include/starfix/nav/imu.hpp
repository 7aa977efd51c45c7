#pragma once
// IMU simulation: angle and velocity increments from the ideal ones with the paper's errors (models.md section 9):
// random-constant biases, white noise (angle / velocity random walk), optional scale factors. Fixed-seeded per trial.
#include <random>

#include "starfix/nav/trajectory.hpp"

namespace starfix::nav {

inline constexpr double kStandardGravity = 9.80665;

struct ImuErrorModel {
  double gyro_bias_deg_h = 0.01;  // 1 sigma per axis, random constant
  double accel_bias_ug = 50.0;    // 1 sigma per axis, random constant
  double arw_deg_rt_h = 0.001;    // angle random walk
  double vrw_ug_rt_hz = 5.0;      // accelerometer white noise density
  double gyro_scale_ppm = 0.0;    // 1 sigma, random constant (not estimated by the filter)
  double accel_scale_ppm = 0.0;

  // SI: rad/s, m/s^2, rad/sqrt(s), m/s^2/sqrt(Hz).
  double gyro_bias() const;
  double accel_bias() const;
  double arw() const;
  double vrw() const;
};

struct ImuErrors {
  Vec3 b_g = Vec3::Zero(), b_a = Vec3::Zero();  // rad/s, m/s^2
  Vec3 s_g = Vec3::Zero(), s_a = Vec3::Zero();  // scale factors (dimensionless)
};

class ImuSimulator {
 public:
  ImuSimulator(const ImuErrorModel& model, double dt, std::uint64_t seed);
  const ImuErrors& errors() const { return errors_; }
  // The measured increment for one ideal one: (1+s) ideal + b dt + white noise.
  ImuIncrement measure(const ImuIncrement& ideal);

 private:
  ImuErrorModel model_;
  double dt_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  ImuErrors errors_;
  double sigma_dtheta_ = 0.0, sigma_dv_ = 0.0;
};

}  // namespace starfix::nav
