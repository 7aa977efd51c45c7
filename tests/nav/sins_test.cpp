// The mechanisation against the truth with perfect IMU data, and the error model F against a numerically perturbed
// mechanisation (models.md section 3: signs change with the convention, so F is checked, not trusted).
#include "starfix/nav/sins.hpp"

#include <gtest/gtest.h>

#include <iostream>

#include "starfix/nav/error_model.hpp"

namespace starfix::nav {
namespace {

const Trajectory& truth() {
  static const Trajectory tr = generate_trajectory(TrajectorySpec::paper(), CameraModel(CameraConfig{}));
  return tr;
}

NavSolution at_truth(const TruthSample& s) {
  NavSolution n;
  n.t = s.t;
  n.r_i = s.r_i;
  n.v_i = s.v_i;
  n.C_i_b = s.q_i_b.toRotationMatrix();
  return n;
}

TEST(Sins, PerfectImuDataFollowTheTruthFor2700s) {
  const Trajectory& tr = truth();
  for (bool constrained : {false, true}) {
    Sins sins(tr.gravity, at_truth(tr.samples.front()), tr.dt);
    for (std::size_t k = 1; k < tr.samples.size(); ++k)
      sins.step(tr.increments[k], !(constrained && !tr.increments[k].powered));
    const TruthSample& end = tr.samples.back();
    std::cout << "perfect IMU, constrained " << constrained << ": " << (sins.solution().r_i - end.r_i).norm() << " m, "
              << (sins.solution().v_i - end.v_i).norm() << " m/s after 2700 s\n";
    EXPECT_LT((sins.solution().r_i - end.r_i).norm(), 1.0) << "constrained " << constrained;
    EXPECT_LT((sins.solution().v_i - end.v_i).norm(), 2e-3);
    EXPECT_LT(rotation_angle_between(quat_from_dcm(sins.solution().C_i_b), end.q_i_b), 1e-9);
  }
}

// Propagates a nominal and a perturbed solution over the same increments; returns the final error.
StateVec propagate_error(const Trajectory& tr, std::size_t k0, std::size_t steps, const StateVec& dx0, bool integrate) {
  NavSolution nominal = at_truth(tr.samples[k0]);
  NavSolution perturbed = nominal;
  // The perturbed solution is the "estimate", the nominal one the "truth": estimate = truth + dx.
  perturbed.r_i += dx0.segment<3>(ix::r);
  perturbed.v_i += dx0.segment<3>(ix::v);
  perturbed.C_i_b = dcm_from_rotvec(-dx0.segment<3>(ix::th)) * perturbed.C_i_b;
  perturbed.b_g += dx0.segment<3>(ix::bg);
  perturbed.b_a += dx0.segment<3>(ix::ba);
  Sins a(tr.gravity, nominal, tr.dt), b(tr.gravity, perturbed, tr.dt);
  for (std::size_t k = k0 + 1; k <= k0 + steps; ++k) {
    a.step(tr.increments[k], integrate);
    b.step(tr.increments[k], integrate);
  }
  const NavSolution& s = a.solution();
  return navigation_error(b.solution(), s.r_i, s.v_i, s.C_i_b, s.b_g, s.b_a);
}

TEST(ErrorModel, DynamicsMatchANumericallyPerturbedMechanisation) {
  const Trajectory& tr = truth();
  // Powered flight (large specific force) and free flight, with and without accelerometer integration.
  for (const auto& [t, integrate] : {std::pair{120.0, true}, std::pair{1200.0, true}, std::pair{1200.0, false}}) {
    const std::size_t k0 = tr.index(t), steps = 40;  // 0.2 s
    const double T = static_cast<double>(steps) * tr.dt;
    // F at the middle of the interval, with the mean specific force from the increments.
    Sins probe(tr.gravity, at_truth(tr.samples[k0]), tr.dt);
    Vec3 f_sum = Vec3::Zero();
    for (std::size_t k = k0 + 1; k <= k0 + steps; ++k) {
      probe.step(tr.increments[k], integrate);
      f_sum += probe.f_i();
    }
    const StateMat F =
        error_dynamics(at_truth(tr.samples[k0 + steps / 2]), f_sum / static_cast<double>(steps), integrate, tr.gravity);
    const StateMat FT = F * T;
    const StateMat Phi = StateMat::Identity() + FT + FT * FT / 2.0 + FT * FT * FT / 6.0;
    const double scale[] = {100.0, 0.1, 2e-4, 1e-7, 1e-4};    // m, m/s, rad, rad/s, m/s^2
    const double rounding[] = {1e-5, 1e-7, 1e-11, 0.0, 0.0};  // what two runs of the same data differ by
    for (int j = 0; j < kNavStates; ++j) {
      StateVec dx0 = StateVec::Zero();
      dx0(j) = scale[j / 3];
      const StateVec got = propagate_error(tr, k0, steps, dx0, integrate);
      const StateVec expected = Phi * dx0;
      for (int i = 0; i < kNavStates; ++i) {
        const double change = std::abs(expected(i) - dx0(i));
        EXPECT_NEAR(got(i), expected(i), 0.02 * change + rounding[i / 3] + 1e-15)
            << "t " << t << " integrate " << integrate << " state " << i << " from column " << j;
      }
    }
  }
}

}  // namespace
}  // namespace starfix::nav
