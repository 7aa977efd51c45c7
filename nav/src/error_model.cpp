#include "starfix/nav/error_model.hpp"

namespace starfix::nav {

StateMat error_dynamics(const NavSolution& nav, const Vec3& f_i, bool integrate_accel, const GravityModel& gravity) {
  StateMat F = StateMat::Zero();
  F.block<3, 3>(ix::r, ix::v) = Mat3::Identity();
  F.block<3, 3>(ix::v, ix::r) = gravity.gradient(nav.r_i);
  if (integrate_accel) {
    F.block<3, 3>(ix::v, ix::th) = skew(f_i);
    F.block<3, 3>(ix::v, ix::ba) = -nav.C_i_b;
  }
  F.block<3, 3>(ix::th, ix::bg) = nav.C_i_b;
  return F;
}

NoiseInput noise_input(const NavSolution& nav, bool integrate_accel) {
  NoiseInput B = NoiseInput::Zero();
  B.block<3, 3>(ix::th, 0) = -nav.C_i_b;
  if (integrate_accel) B.block<3, 3>(ix::v, 3) = nav.C_i_b;
  return B;
}

Discrete discretize(const StateMat& F, const NoiseInput& B, const Eigen::Matrix<double, 6, 1>& q_density, double dt) {
  Discrete d;
  d.Phi = StateMat::Identity() + F * dt;
  d.Gamma = 0.5 * (StateMat::Identity() + d.Phi) * B * dt;
  d.w_sigma = (q_density / dt).cwiseSqrt();
  d.Qd = d.Gamma * (q_density / dt).asDiagonal() * d.Gamma.transpose();
  return d;
}

void apply_feedback(NavSolution& nav, const StateVec& dx) {
  nav.r_i -= dx.segment<3>(ix::r);
  nav.v_i -= dx.segment<3>(ix::v);
  // C^ = (I - [theta x]) C  =>  C = exp([theta x]) C^ (to first order; the exponential keeps C orthonormal).
  nav.C_i_b = dcm_from_rotvec(dx.segment<3>(ix::th)) * nav.C_i_b;
  nav.b_g -= dx.segment<3>(ix::bg);
  nav.b_a -= dx.segment<3>(ix::ba);
  nav.h_bias_m -= dx(ix::hb);
}

StateVec navigation_error(const NavSolution& nav, const Vec3& r_i, const Vec3& v_i, const Mat3& C_i_b, const Vec3& b_g,
                          const Vec3& b_a) {
  StateVec e = StateVec::Zero();
  e.segment<3>(ix::r) = nav.r_i - r_i;
  e.segment<3>(ix::v) = nav.v_i - v_i;
  // C^ C^T = exp(-[theta x])  =>  theta = -rotvec(C^ C^T).
  e.segment<3>(ix::th) = -rotvec_from_dcm(nav.C_i_b * C_i_b.transpose());
  e.segment<3>(ix::bg) = nav.b_g - b_g;
  e.segment<3>(ix::ba) = nav.b_a - b_a;
  e(ix::hb) = 0.0;
  return e;
}

}  // namespace starfix::nav
