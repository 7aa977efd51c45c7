// The shared symmetric solves against closed forms: Cramer's rule, the 2x2 adjugate, a Cholesky factor worked by
// hand, a fixed-size matrix passed without a copy, and NaN (never a plausible number) where the factorisation fails.
#include "starfix/core/linalg.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace starfix {
namespace {

TEST(Linalg, SolveSymmetricMatchesCramersRule) {
  Eigen::Matrix3d A;
  A << 4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0;
  const Eigen::Vector3d b(1.0, -2.0, 0.5);
  const double det = A.determinant();
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix3d Ak = A;
    Ak.col(k) = b;
    EXPECT_NEAR(solve_symmetric(A, b)(k), Ak.determinant() / det, 1e-14) << "unknown " << k;
  }
  // Several right-hand sides at once, each column its own solve.
  Eigen::Matrix<double, 3, 2> B;
  B << b, 2.0 * b;
  const Eigen::MatrixXd X = solve_symmetric(A, B);
  ASSERT_EQ(X.rows(), 3);
  ASSERT_EQ(X.cols(), 2);
  EXPECT_LT((X.col(1) - 2.0 * X.col(0)).norm(), 1e-14);
}

TEST(Linalg, InverseOfA2x2IsTheAdjugateOverTheDeterminant) {
  Eigen::Matrix2d A;
  A << 5.0, 2.0, 2.0, 3.0;  // det 11
  Eigen::Matrix2d adj_over_det;
  adj_over_det << 3.0 / 11.0, -2.0 / 11.0, -2.0 / 11.0, 5.0 / 11.0;
  EXPECT_LT((inverse_symmetric(A) - adj_over_det).cwiseAbs().maxCoeff(), 1e-15);
  // A 16x16 state covariance (the filter's size), spanning 12 orders of magnitude as the navigator's does.
  Eigen::Matrix<double, 16, 16> M = Eigen::Matrix<double, 16, 16>::Zero();
  for (int i = 0; i < 16; ++i) M(i, i) = std::pow(10.0, -6.0 + 0.8 * i);
  for (int i = 0; i + 1 < 16; ++i) M(i, i + 1) = M(i + 1, i) = 0.3 * std::sqrt(M(i, i) * M(i + 1, i + 1));
  const Eigen::Matrix<double, 16, 16> Minv = inverse_symmetric(M);
  const Eigen::Matrix<double, 16, 16> D = M.diagonal().cwiseSqrt().asDiagonal();
  // In the correlation scaling the product is the identity to rounding.
  EXPECT_LT((D * Minv * M * D.inverse() - Eigen::Matrix<double, 16, 16>::Identity()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Linalg, CholeskyFactorOfAWorkedExample) {
  Eigen::Matrix2d A;
  A << 4.0, 2.0, 2.0, 5.0;  // L = [2 0; 1 2]
  const Eigen::MatrixXd L = cholesky_lower(A);
  EXPECT_DOUBLE_EQ(L(0, 0), 2.0);
  EXPECT_DOUBLE_EQ(L(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(L(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(L(1, 1), 2.0);
}

TEST(Linalg, FailuresAreNanNotNumbers) {
  Eigen::Matrix2d indefinite;
  indefinite << 1.0, 2.0, 2.0, 1.0;  // eigenvalues 3 and -1
  EXPECT_TRUE(cholesky_lower(indefinite).array().isNaN().all());
  Eigen::Matrix2d nan = Eigen::Matrix2d::Identity();
  nan(1, 1) = std::nan("");
  // Eigen's pivoting alone would pass over this NaN and return a finite solution.
  EXPECT_TRUE(cholesky_lower(nan).array().isNaN().all());
  EXPECT_TRUE(solve_symmetric(nan, Eigen::Vector2d(1.0, 1.0)).array().isNaN().all());
  // A zero pivot before a nonzero one: [0 1; 1 0] has no LDL^T with a diagonal D.
  Eigen::Matrix2d zero_pivot;
  zero_pivot << 0.0, 1.0, 1.0, 0.0;
  EXPECT_TRUE(inverse_symmetric(zero_pivot).array().isNaN().all());
}

}  // namespace
}  // namespace starfix
