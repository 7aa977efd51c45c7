#pragma once
// A linear world run beside a trial: its error state x starts from the filter's P0, moves with the filter's own
// Phi and noise, and is measured with the filter's own H and R (z = H x + v) wherever the filter fused a
// measurement; a second information filter estimates it. Its estimation errors are consistent with the covariance by
// construction, so the share of its trials that pass the 3-sigma checks is what an exactly consistent filter
// achieves on this trajectory with these measurements: the reference for the navigator's own share.
//
// The same share has an exact value, which the twin also computes. Between two check epochs the estimation error
// moves as e <- Phi e + Gamma w (prediction) and e <- (I - K H) e - K v = P+ (P-)^-1 e - K v (update). With Psi(j,i)
// the product of those factors from check i to check j, the errors at the checks are jointly Gaussian:
// E[e_i e_i^T] = P_i and E[e_j e_i^T] = Psi(j,i) P_i (the later noises are independent of e_i). The probability that
// every component is within k sigma at every check is that of a box under this Gaussian, found by sampling it.
#include <cstdint>
#include <random>
#include <vector>

#include "starfix/nav/error_model.hpp"
#include "starfix/nav/information_filter.hpp"

namespace starfix::nav {

class LinearTwin {
 public:
  LinearTwin(const StateMat& P0, const StateVec& scale, std::uint64_t seed);

  void predict(const Discrete& d);
  // A measurement that the navigator fused, with its H and R.
  void add(const Eigen::MatrixXd& H, const Eigen::MatrixXd& R);
  // Applies what was added (as the navigator does at the same epoch) and feeds the estimate back.
  void update();
  // Estimate minus truth. After the feedback the estimate is zero.
  StateVec error() const { return -x_; }

  // Marks a check epoch: keeps the covariance here and the error transition from the previous mark.
  void mark_check();
  // The probability that an exactly consistent filter has each of the first n_checked states within k_sigma of its
  // sigma at every marked epoch, from `draws` samples of the errors' joint Gaussian (seeded: reproducible).
  double all_within_probability(double k_sigma, int n_checked, int draws, std::uint64_t seed) const;

 private:
  StateVec s_;  // the filter's scale: Psi and the covariances are kept in scaled coordinates
  InformationFilter filter_;
  StateMat psi_s_ = StateMat::Identity();  // error transition since the last mark
  std::vector<StateMat> check_P_s_, check_psi_s_;
  StateVec x_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

}  // namespace starfix::nav
