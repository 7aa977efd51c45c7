#include "starfix/core/linalg.hpp"

#include <Eigen/Cholesky>
#include <limits>

namespace starfix {
namespace {

Eigen::MatrixXd nan_like(Eigen::Index rows, Eigen::Index cols) {
  return Eigen::MatrixXd::Constant(rows, cols, std::numeric_limits<double>::quiet_NaN());
}

}  // namespace

Eigen::MatrixXd solve_symmetric(const Eigen::Ref<const Eigen::MatrixXd>& A,
                                const Eigen::Ref<const Eigen::MatrixXd>& B) {
  // Eigen's pivoting passes over a NaN on the diagonal and can return finite numbers: test for it first.
  if (!A.allFinite()) return nan_like(A.cols(), B.cols());
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  if (ldlt.info() != Eigen::Success) return nan_like(A.cols(), B.cols());
  return ldlt.solve(B);
}

Eigen::MatrixXd inverse_symmetric(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  return solve_symmetric(A, Eigen::MatrixXd::Identity(A.rows(), A.cols()));
}

Eigen::MatrixXd cholesky_lower(const Eigen::Ref<const Eigen::MatrixXd>& A) {
  const Eigen::LLT<Eigen::MatrixXd> llt(A);
  if (!A.allFinite() || llt.info() != Eigen::Success) return nan_like(A.rows(), A.cols());
  return llt.matrixL();
}

}  // namespace starfix
