#include "starfix/nav/linear_twin.hpp"

#include <Eigen/Cholesky>

namespace starfix::nav {

LinearTwin::LinearTwin(const StateMat& P0, const StateVec& scale, std::uint64_t seed)
    : filter_(P0, scale), rng_(seed) {
  const StateMat L = Eigen::LLT<StateMat>(P0).matrixL();
  StateVec n;
  for (int i = 0; i < kStates; ++i) n(i) = normal_(rng_);
  x_ = L * n;
}

void LinearTwin::predict(const Discrete& d) {
  Eigen::Matrix<double, 6, 1> w;
  for (int i = 0; i < 6; ++i) w(i) = d.w_sigma(i) * normal_(rng_);
  x_ = d.Phi * x_ + d.Gamma * w;
  filter_.predict(d.Phi, d.Qd);
}

void LinearTwin::add(const Eigen::MatrixXd& H, const Eigen::MatrixXd& R) {
  const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(R).matrixL();
  Eigen::VectorXd v(R.rows());
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = normal_(rng_);
  filter_.add(H, R, H * x_ + L * v, 0.0);  // the navigator has gated it already
}

void LinearTwin::update() {
  if (filter_.pending()) x_ -= filter_.update_and_reset();
}

}  // namespace starfix::nav
