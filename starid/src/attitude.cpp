#include "starfix/starid/attitude.hpp"

#include <Eigen/LU>
#include <array>
#include <cmath>

#include "starfix/core/linalg.hpp"

namespace starfix::starid {

namespace {

Eigen::Matrix3d attitude_profile(const std::vector<VectorPair>& pairs, double& weight_sum) {
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();
  weight_sum = 0.0;
  for (const auto& p : pairs) {
    B += p.weight * p.b_s * p.r_i.transpose();
    weight_sum += p.weight;
  }
  return B;
}

}  // namespace

Mat3 svd_attitude(const std::vector<VectorPair>& pairs) {
  double w = 0.0;
  return nearest_rotation(attitude_profile(pairs, w));
}

namespace {

// QUEST for one choice of reference frame. Returns false when the Gibbs vector is ill-conditioned (a rotation
// near 180 deg), so the caller can rotate the reference frame (Shuster's method of sequential rotations).
bool quest_gibbs(const std::vector<VectorPair>& pairs, Mat3& A) {
  double lambda0 = 0.0;
  const Eigen::Matrix3d B = attitude_profile(pairs, lambda0);
  const Eigen::Matrix3d S = B + B.transpose();
  const double sigma = B.trace();
  const Eigen::Vector3d z(B(1, 2) - B(2, 1), B(2, 0) - B(0, 2), B(0, 1) - B(1, 0));
  // Characteristic equation of K (Shuster 1981): lambda^4 - (a + b) lambda^2 - c lambda + (a b + c sigma - d) = 0.
  // trace(adj S) is the sum of the principal 2x2 minors (S may be singular).
  const double kappa = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0) + S(0, 0) * S(2, 2) - S(0, 2) * S(2, 0) +
                       S(1, 1) * S(2, 2) - S(1, 2) * S(2, 1);
  const double delta = S.determinant();
  const double a = sigma * sigma - kappa;
  const double b = sigma * sigma + z.dot(z);
  const double c = delta + z.dot(S * z);
  const double d = z.dot(S * S * z);
  double lambda = lambda0;
  for (int it = 0; it < 20; ++it) {
    const double f = ((lambda * lambda - (a + b)) * lambda - c) * lambda + (a * b + c * sigma - d);
    const double df = (4.0 * lambda * lambda - 2.0 * (a + b)) * lambda - c;
    if (df == 0.0) break;
    const double step = f / df;
    lambda -= step;
    if (std::abs(step) < 1e-15 * lambda0) break;
  }
  // Gibbs vector y = [(lambda + sigma) I - S]^-1 z.
  const Eigen::Matrix3d M = (lambda + sigma) * Eigen::Matrix3d::Identity() - S;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(M);
  if (!lu.isInvertible()) return false;
  const Eigen::Vector3d y = lu.solve(z);
  if (!y.allFinite() || y.norm() > 3.0) return false;  // rotation beyond ~143 deg: precision suffers
  // Shuster's attitude matrix from q = (y, 1)/sqrt(1 + |y|^2): A = (q4^2 - |q|^2) I + 2 q q^T - 2 q4 [q x].
  const double q4 = 1.0 / std::sqrt(1.0 + y.squaredNorm());
  const Eigen::Vector3d q = y * q4;
  A = (q4 * q4 - q.squaredNorm()) * Eigen::Matrix3d::Identity() + 2.0 * q * q.transpose() - 2.0 * q4 * skew(q);
  // The attitude must achieve the eigenvalue it came from, sum w b.(A r) = lambda: a nearly singular system can
  // return a finite but wrong Gibbs vector (seen for turns near 180 deg about the boresight of a narrow field).
  double gain = 0.0;
  for (const auto& p : pairs) gain += p.weight * p.b_s.dot(A * p.r_i);
  return std::abs(gain - lambda) <= 1e-8 * lambda0;
}

}  // namespace

Mat3 quest(const std::vector<VectorPair>& pairs) {
  // Method of sequential rotations: if the attitude is near 180 deg from the reference frame, solve in a
  // reference frame turned by 180 deg about x, y or z (r' = T r) and undo it (A = A' T).
  const std::array<Eigen::Vector3d, 4> diag{Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, -1, -1),
                                            Eigen::Vector3d(-1, 1, -1), Eigen::Vector3d(-1, -1, 1)};
  for (const auto& t : diag) {
    std::vector<VectorPair> turned = pairs;
    for (auto& p : turned) p.r_i = t.cwiseProduct(p.r_i);
    Mat3 A;
    if (quest_gibbs(turned, A)) return A * t.asDiagonal();
  }
  return svd_attitude(pairs);
}

AttitudeEstimate refine_attitude(const std::vector<StarMatch>& matches, const CameraModel& camera,
                                 const Mat3& C_s_i_init, int iterations) {
  AttitudeEstimate est;
  est.C_s_i = C_s_i_init;
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  for (int it = 0; it <= iterations; ++it) {
    info.setZero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    est.chi2 = 0.0;
    est.residuals_px.clear();
    for (const StarMatch& m : matches) {
      const Vec3 u = est.C_s_i * m.r_i;
      const auto p = camera.project(u);
      if (!p) continue;
      // d pixel / d u_s by central differences of the projection (exact enough: the camera is smooth), and
      // d u_s / d theta = [u x] for C_s_i = exp(-[theta x]) C_s_i_est (a sensor-frame perturbation).
      const Eigen::Matrix<double, 2, 3> J_pu = camera.projection_jacobian(u);
      const Eigen::Matrix<double, 2, 3> H = J_pu * skew(u);
      const Eigen::Matrix2d W = m.cov_px.inverse();
      const Eigen::Vector2d r(m.p.x - p->x, m.p.y - p->y);
      info += H.transpose() * W * H;
      g += H.transpose() * W * r;
      est.chi2 += r.dot(W * r);
      est.residuals_px.push_back(r);
    }
    if (it == iterations) break;
    const Eigen::Vector3d theta = solve_symmetric(info, g);
    // The residual r = p_meas - p(theta=0) ~ H theta: the measured attitude is exp(-[theta x]) C_s_i.
    est.C_s_i = orthonormalize(dcm_from_rotvec(-theta) * est.C_s_i);
  }
  est.P = info.inverse();
  return est;
}

}  // namespace starfix::starid
