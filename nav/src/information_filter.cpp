#include "starfix/nav/information_filter.hpp"

#include <cmath>
#include <stdexcept>

#include "starfix/core/linalg.hpp"

namespace starfix::nav {
namespace {

// Regularised lower incomplete gamma P(a, x): series below a + 1, Lentz continued fraction above.
double gamma_p(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double log_prefactor = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000 && std::abs(term) > 1e-16 * std::abs(sum); ++n) {
      term *= x / (a + n);
      sum += term;
    }
    return sum * std::exp(log_prefactor);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(log_prefactor) * h;
}

StateMat symmetric_inverse(const StateMat& A) {
  const StateMat inverse = inverse_symmetric(0.5 * (A + A.transpose()));
  if (!inverse.allFinite()) throw std::runtime_error("information filter: matrix not invertible");
  return inverse;
}

}  // namespace

double chi2_cdf(double x, int k) {
  return gamma_p(0.5 * k, 0.5 * x);
}

double chi2_quantile(double p, int k) {
  if (!(p > 0.0 && p < 1.0) || k < 1) throw std::invalid_argument("chi2_quantile: need 0 < p < 1 and k >= 1");
  double lo = 0.0, hi = k + 20.0 * std::sqrt(2.0 * k) + 50.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi2_cdf(mid, k) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

InformationFilter::InformationFilter(const StateMat& P0, const StateVec& scale) : s_(scale) {
  const Eigen::DiagonalMatrix<double, kStates> Sinv(s_.cwiseInverse());
  P_pred_ = Sinv * P0 * Sinv;
  Y_ = symmetric_inverse(P_pred_);
}

void InformationFilter::predict(const StateMat& Phi, const StateMat& Qd) {
  const Eigen::DiagonalMatrix<double, kStates> S(s_), Sinv(s_.cwiseInverse());
  const StateMat Phi_s = Sinv * Phi * S;
  const StateMat P = symmetric_inverse(Y_);
  const StateVec x = P * y_;
  P_pred_ = Phi_s * P * Phi_s.transpose() + Sinv * Qd * Sinv;
  P_pred_ = 0.5 * (P_pred_ + P_pred_.transpose());
  x_pred_ = Phi_s * x;
  Y_ = symmetric_inverse(P_pred_);
  y_ = Y_ * x_pred_;
}

InformationFilter::GateResult InformationFilter::add(const Eigen::MatrixXd& H, const Eigen::MatrixXd& R,
                                                     const Eigen::VectorXd& z, double gate) {
  const Eigen::MatrixXd Hs = H * s_.asDiagonal();  // H x = (H S)(S^-1 x)
  const Eigen::VectorXd nu = z - Hs * x_pred_;
  const Eigen::MatrixXd Sinn = Hs * P_pred_ * Hs.transpose() + R;
  GateResult g;
  g.d2 = nu.dot(solve_symmetric(Sinn, nu).col(0));
  g.accepted = gate <= 0.0 || g.d2 <= gate;
  if (!g.accepted) return g;
  const Eigen::MatrixXd Rinv_H = solve_symmetric(R, Hs);
  Y_ += Hs.transpose() * Rinv_H;
  y_ += Rinv_H.transpose() * z;
  pending_ = true;
  return g;
}

StateVec InformationFilter::update_and_reset() {
  P_pred_ = symmetric_inverse(Y_);
  const StateVec x = P_pred_ * y_;
  y_.setZero();
  x_pred_.setZero();
  pending_ = false;
  return s_.cwiseProduct(x);
}

StateMat InformationFilter::covariance() const {
  const Eigen::DiagonalMatrix<double, kStates> S(s_);
  return S * symmetric_inverse(Y_) * S;
}

}  // namespace starfix::nav
