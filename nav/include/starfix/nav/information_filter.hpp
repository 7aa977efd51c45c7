#pragma once
// The information filter (models.md section 3): Y = P^-1, y = Y x. Prediction through the covariance,
// P- = Phi Y^-1 Phi^T + Qd, Y- = (P-)^-1; the update sums every source present at the epoch,
// Y+ = Y- + sum H^T R^-1 H, y+ = y- + sum H^T R^-1 z, so multi-rate fusion is just which sources are present.
// Each source is gated first with a chi-square test on its innovation against the predicted covariance: a rejected
// measurement is counted and never fused.
//
// The states span 12 orders of magnitude in variance (km^2 of position, (1e-8 rad/s)^2 of gyro bias): the filter
// works internally on x / s with a fixed per-state scale s (the initial sigmas), which keeps the inversions well
// conditioned; the interface is in physical units.
#include <Eigen/Core>

#include "starfix/nav/error_model.hpp"

namespace starfix::nav {

// Chi-square quantile (inverse CDF) for k degrees of freedom, by bisection on the regularised gamma function.
double chi2_quantile(double p, int k);
double chi2_cdf(double x, int k);

class InformationFilter {
 public:
  InformationFilter(const StateMat& P0, const StateVec& scale);

  void predict(const StateMat& Phi, const StateMat& Qd);
  // Gates the source (z = H x + v, v ~ N(0, R)) on its innovation at the predicted state; adds it to the pending
  // sum when the squared Mahalanobis distance is below gate (<= 0 disables the gate). Returns the distance.
  struct GateResult {
    bool accepted = false;
    double d2 = 0.0;
  };
  GateResult add(const Eigen::MatrixXd& H, const Eigen::MatrixXd& R, const Eigen::VectorXd& z, double gate);
  bool pending() const { return pending_; }
  // Applies the pending sum; returns the state estimate x = Y^-1 y (physical units) and zeroes it, as the caller
  // feeds it back into the navigation solution.
  StateVec update_and_reset();

  StateMat covariance() const;  // physical units
  const StateMat& information_scaled() const { return Y_; }
  // The covariance new measurements are gated against, scaled: the predicted one until an update, then the updated.
  const StateMat& prior_covariance_scaled() const { return P_pred_; }

 private:
  StateVec s_;                     // scale
  StateMat Y_;                     // information, scaled coordinates
  StateVec y_ = StateVec::Zero();  // information vector, scaled
  StateMat P_pred_;                // predicted covariance (scaled), for gating
  StateVec x_pred_ = StateVec::Zero();
  bool pending_ = false;
};

}  // namespace starfix::nav
