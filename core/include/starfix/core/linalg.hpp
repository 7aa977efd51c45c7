#pragma once
// Dense symmetric solves, compiled once for the whole project. Eigen's decompositions are templates instantiated
// per matrix size in every file that calls them: an LDLT of a fixed 4x4 costs ~4 s of compile, the four centroid
// fits' solves and inverses were 38 of centroid.cpp's 44 s. Here they run on dynamic sizes, instantiated in one file;
// for the 2-16 unknowns of this code's solves that costs an allocation (~0.1 us) beside the microseconds of work around
// each.
#include <Eigen/Core>

namespace starfix {

// A^-1 B for a symmetric positive semi-definite A (Eigen's LDLT with symmetric pivoting: A's lower triangle is read).
// All NaN where A holds a NaN or an infinity or the factorisation fails (a zero pivot before a nonzero one), so that
// the failure propagates and is never taken for a solution.
Eigen::MatrixXd solve_symmetric(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B);

// A^-1 for a symmetric positive (semi-)definite A, by the same factorisation; all NaN where it fails.
Eigen::MatrixXd inverse_symmetric(const Eigen::Ref<const Eigen::MatrixXd>& A);

// The lower Cholesky factor L of a symmetric positive-definite A (A = L L^T, A's lower triangle read); all NaN where
// A is not positive definite or not finite.
Eigen::MatrixXd cholesky_lower(const Eigen::Ref<const Eigen::MatrixXd>& A);

}  // namespace starfix
