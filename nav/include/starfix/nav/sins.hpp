#pragma once
// Strapdown inertial navigation in the inertial frame i (models.md section 2): attitude from the gyro increments
// with the two-sample coning correction, velocity from the accelerometer increments with rotation and sculling
// corrections, J2 gravity at the extrapolated mid-step position. The constraint flag c: with c = 0 (free flight
// under the weightlessness constraint) the accelerometer output is not integrated.
#include "starfix/nav/gravity.hpp"
#include "starfix/nav/trajectory.hpp"

namespace starfix::nav {

struct NavSolution {
  double t = 0.0;
  Vec3 r_i = Vec3::Zero(), v_i = Vec3::Zero();
  Mat3 C_i_b = Mat3::Identity();
  Vec3 b_g = Vec3::Zero(), b_a = Vec3::Zero();  // bias estimates, subtracted from the IMU output
  double h_bias_m = 0.0;                        // estimated bias of the refraction model's apparent heights
};

class Sins {
 public:
  Sins(const GravityModel& gravity, const NavSolution& initial, double dt);
  // One IMU interval with the measured (raw) increments; integrate_accel is the constraint flag c.
  void step(const ImuIncrement& raw, bool integrate_accel);
  const NavSolution& solution() const { return nav_; }
  NavSolution& solution() { return nav_; }
  // The specific force in i over the last step (bias-corrected, whether integrated or not).
  const Vec3& f_i() const { return f_i_; }
  const GravityModel& gravity() const { return gravity_; }

 private:
  GravityModel gravity_;
  NavSolution nav_;
  double dt_;
  Vec3 prev_dtheta_ = Vec3::Zero(), prev_dv_ = Vec3::Zero();
  Vec3 f_i_ = Vec3::Zero();
};

}  // namespace starfix::nav
