#pragma once
// A linear world run beside a trial: its error state x starts from the filter's P0, moves with the filter's own
// Phi and noise, and is measured with the filter's own H and R (z = H x + v) wherever the filter fused a
// measurement; a second information filter estimates it. Its estimation errors are consistent with the covariance by
// construction, so the share of its trials that pass the 3-sigma checks is what an exactly consistent filter
// achieves on this trajectory with these measurements: the reference for the navigator's own share.
#include <cstdint>
#include <random>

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

 private:
  InformationFilter filter_;
  StateVec x_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

}  // namespace starfix::nav
