#pragma once
// The 15-state error model (models.md section 3) in this project's convention (docs/nav.md), plus one state for
// the refraction model's apparent-height bias (docs/nav.md says why):
//   x = [dr, dv, theta, db_g, db_a, db_h], d = estimate - truth, C^_i_b = (I - [theta x]) C_i_b, theta resolved in i.
//   dr' = dv
//   dv' = G dr + c ([f_i x] theta - C_i_b db_a) + c C_i_b n_a
//   theta' = C_i_b db_g - C_i_b n_g
//   db_g' = db_a' = db_h' = 0 (random constants)
// c is the constraint flag: 0 in free flight with the weightlessness constraint (the accelerometer is not integrated).
#include <Eigen/Core>

#include "starfix/nav/sins.hpp"

namespace starfix::nav {

inline constexpr int kStates = 16;
inline constexpr int kNavStates = 15;  // the states with a truth (NEES and 3-sigma checks use these)
using StateVec = Eigen::Matrix<double, kStates, 1>;
using StateMat = Eigen::Matrix<double, kStates, kStates>;
using NoiseInput = Eigen::Matrix<double, kStates, 6>;

// Offsets of the state blocks.
namespace ix {
inline constexpr int r = 0, v = 3, th = 6, bg = 9, ba = 12, hb = 15;
}

StateMat error_dynamics(const NavSolution& nav, const Vec3& f_i, bool integrate_accel, const GravityModel& gravity);
// Noise input B for w = [n_g, n_a] (gyro and accelerometer white noise).
NoiseInput noise_input(const NavSolution& nav, bool integrate_accel);

struct Discrete {
  StateMat Phi;
  StateMat Qd;
  NoiseInput Gamma;                      // noise input of one step
  Eigen::Matrix<double, 6, 1> w_sigma;  // sigma of the per-step noise w: Qd = Gamma diag(w_sigma^2) Gamma^T
};
// The paper's discretisation: Phi = I + F dt, Gamma = 1/2 (I + Phi) B dt with the per-step noise covariance
// q / dt (q: the white-noise densities), so Qd = Gamma (q/dt) Gamma^T.
Discrete discretize(const StateMat& F, const NoiseInput& B, const Eigen::Matrix<double, 6, 1>& q_density, double dt);

// Feeds an estimated error back into the navigation solution (the estimate minus the error).
void apply_feedback(NavSolution& nav, const StateVec& dx);

// The error of a solution against the truth, in the state's convention (biases against the true biases; the
// refraction bias has no truth and its error is left 0).
StateVec navigation_error(const NavSolution& nav, const Vec3& r_i, const Vec3& v_i, const Mat3& C_i_b, const Vec3& b_g,
                          const Vec3& b_a);

}  // namespace starfix::nav
