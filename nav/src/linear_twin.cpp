#include "starfix/nav/linear_twin.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <stdexcept>

#include "starfix/core/linalg.hpp"

namespace starfix::nav {

LinearTwin::LinearTwin(const StateMat& P0, const StateVec& scale, std::uint64_t seed)
    : s_(scale), filter_(P0, scale), rng_(seed) {
  const StateMat L = cholesky_lower(P0);
  StateVec n;
  for (int i = 0; i < kStates; ++i) n(i) = normal_(rng_);
  x_ = L * n;
}

void LinearTwin::predict(const Discrete& d) {
  Eigen::Matrix<double, 6, 1> w;
  for (int i = 0; i < 6; ++i) w(i) = d.w_sigma(i) * normal_(rng_);
  x_ = d.Phi * x_ + d.Gamma * w;
  filter_.predict(d.Phi, d.Qd);
  if (!check_P_s_.empty()) psi_s_ = s_.cwiseInverse().asDiagonal() * d.Phi * s_.asDiagonal() * psi_s_;
}

void LinearTwin::add(const Eigen::MatrixXd& H, const Eigen::MatrixXd& R) {
  const Eigen::MatrixXd L = cholesky_lower(R);
  Eigen::VectorXd v(R.rows());
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = normal_(rng_);
  filter_.add(H, R, H * x_ + L * v, 0.0);  // the navigator has gated it already
}

void LinearTwin::update() {
  if (!filter_.pending()) return;
  const StateMat P_minus = filter_.prior_covariance_scaled();
  x_ -= filter_.update_and_reset();
  if (!check_P_s_.empty()) {
    // I - K H = P+ (P-)^-1; both symmetric, so it is the transpose of (P-)^-1 P+.
    const StateMat I_KH = solve_symmetric(P_minus, filter_.prior_covariance_scaled()).transpose();
    psi_s_ = I_KH * psi_s_;
  }
}

void LinearTwin::mark_check() {
  check_P_s_.push_back(filter_.prior_covariance_scaled());
  if (check_P_s_.size() > 1) check_psi_s_.push_back(psi_s_);
  psi_s_.setIdentity();
}

double LinearTwin::all_within_probability(double k_sigma, int n_checked, int draws, std::uint64_t seed) const {
  if (n_checked < 1 || n_checked > kStates || draws < 1)
    throw std::invalid_argument("all_within_probability: need 1 <= n_checked <= states and draws >= 1");
  const int m = static_cast<int>(check_P_s_.size());
  if (m == 0) return 1.0;
  // The joint covariance of the errors at the checks, block (j, i) = Psi(j, i) P_i for j >= i.
  const int N = kStates * m;
  Eigen::MatrixXd joint(N, N);
  for (int i = 0; i < m; ++i) {
    Eigen::MatrixXd block = check_P_s_[i];
    for (int j = i; j < m; ++j) {
      if (j > i) block = check_psi_s_[j - 1] * block;
      joint.block(j * kStates, i * kStates, kStates, kStates) = block;
      joint.block(i * kStates, j * kStates, kStates, kStates) = block.transpose();
    }
  }
  // The checked components only, as correlations (each check is |e| <= k sigma of its own marginal).
  const int n = n_checked * m;
  Eigen::MatrixXd C(n, n);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      C(a, b) = joint((a / n_checked) * kStates + a % n_checked, (b / n_checked) * kStates + b % n_checked);
  const Eigen::VectorXd inv_sd = C.diagonal().cwiseSqrt().cwiseInverse();
  C = inv_sd.asDiagonal() * C * inv_sd.asDiagonal();
  // A component's error that no measurement touches is the same at every check: C is only semi-definite.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (C + C.transpose()));
  const Eigen::MatrixXd L = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();

  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  constexpr int kBatch = 1000;
  int within = 0;
  for (int done = 0; done < draws; done += kBatch) {
    const int count = std::min(kBatch, draws - done);
    Eigen::MatrixXd noise(n, count);
    for (int c = 0; c < count; ++c)
      for (int r = 0; r < n; ++r) noise(r, c) = normal(rng);
    const Eigen::MatrixXd z = L * noise;
    for (int c = 0; c < count; ++c) within += z.col(c).cwiseAbs().maxCoeff() <= k_sigma ? 1 : 0;
  }
  return static_cast<double>(within) / draws;
}

}  // namespace starfix::nav
