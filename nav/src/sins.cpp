#include "starfix/nav/sins.hpp"

namespace starfix::nav {

Sins::Sins(const GravityModel& gravity, const NavSolution& initial, double dt)
    : gravity_(gravity), nav_(initial), dt_(dt) {}

void Sins::step(const ImuIncrement& raw, bool integrate_accel) {
  const Vec3 dtheta = raw.dtheta_b - nav_.b_g * dt_;
  const Vec3 dv = raw.dv_b - nav_.b_a * dt_;
  // Two-sample coning and sculling (the previous interval's increments as the second sample).
  const Vec3 phi = dtheta + prev_dtheta_.cross(dtheta) / 12.0;
  const Vec3 dv_b = dv + 0.5 * dtheta.cross(dv) + (prev_dtheta_.cross(dv) + prev_dv_.cross(dtheta)) / 12.0;
  const Vec3 dv_i = nav_.C_i_b * dv_b;
  f_i_ = dv_i / dt_;
  nav_.C_i_b = nav_.C_i_b * dcm_from_rotvec(phi);
  const Vec3 r_mid = nav_.r_i + 0.5 * dt_ * nav_.v_i;
  const Vec3 v_new = nav_.v_i + (integrate_accel ? dv_i : Vec3::Zero()) + gravity_.acceleration(r_mid) * dt_;
  nav_.r_i += 0.5 * dt_ * (nav_.v_i + v_new);
  nav_.v_i = v_new;
  nav_.t += dt_;
  prev_dtheta_ = dtheta;
  prev_dv_ = dv;
}

}  // namespace starfix::nav
