#include "starfix/core/rotation.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace starfix {

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

Vec3 unskew(const Mat3& M) {
  return 0.5 * Vec3(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
}

Mat3 dcm_from_rotvec(const Vec3& phi) {
  const double a2 = phi.squaredNorm();
  const double a = std::sqrt(a2);
  // sin(a)/a and (1-cos a)/a^2 by series below 1e-4 rad, where the closed forms lose digits.
  const double s = a < 1e-4 ? 1.0 - a2 / 6.0 : std::sin(a) / a;
  const double c = a < 1e-4 ? 0.5 - a2 / 24.0 : (1.0 - std::cos(a)) / a2;
  const Mat3 K = skew(phi);
  return Mat3::Identity() + s * K + c * K * K;
}

Quat quat_from_rotvec(const Vec3& phi) {
  const double a = phi.norm();
  const double k = a < 1e-4 ? 0.5 - a * a / 48.0 : std::sin(0.5 * a) / a;
  const Vec3 xyz = k * phi;
  return Quat(std::cos(0.5 * a), xyz.x(), xyz.y(), xyz.z());
}

Vec3 rotvec_from_quat(const Quat& q_in) {
  Quat q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation: angle in [0, pi]
  const double s = q.vec().norm();
  const double angle = 2.0 * std::atan2(s, q.w());
  // angle/s -> 2 as s -> 0 (series keeps full precision for tiny rotations).
  const double k = s < 1e-8 ? 2.0 / q.w() : angle / s;
  return k * q.vec();
}

Quat quat_from_dcm(const Mat3& C) {
  Quat q(C);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

Vec3 rotvec_from_dcm(const Mat3& C) {
  return rotvec_from_quat(quat_from_dcm(C));
}

Mat3 dcm_from_euler321(const Euler321& e) {
  return (Eigen::AngleAxisd(e.yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(e.pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(e.roll, Vec3::UnitX()))
      .toRotationMatrix();
}

Euler321 euler321_from_dcm(const Mat3& C) {
  // C = Rz(yaw) Ry(pitch) Rx(roll): C(2,0) = -sin(pitch), C(2,1)/C(2,2) = tan(roll), C(1,0)/C(0,0) = tan(yaw).
  Euler321 e;
  e.pitch = std::asin(std::clamp(-C(2, 0), -1.0, 1.0));
  e.roll = std::atan2(C(2, 1), C(2, 2));
  e.yaw = std::atan2(C(1, 0), C(0, 0));
  return e;
}

double rotation_angle_between(const Quat& q1, const Quat& q2) {
  const double d = std::abs(q1.normalized().dot(q2.normalized()));
  // 2*acos(d) is ill-conditioned near d = 1; use the vector part of the relative quaternion instead.
  const Quat dq = q1.normalized().conjugate() * q2.normalized();
  return 2.0 * std::atan2(dq.vec().norm(), d);
}

Mat3 orthonormalize(const Mat3& C) {
  Eigen::JacobiSVD<Mat3> svd(C, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

Mat3 nearest_rotation(const Mat3& M) {
  Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double d = svd.matrixU().determinant() * svd.matrixV().determinant();
  return svd.matrixU() * Eigen::Vector3d(1.0, 1.0, d).asDiagonal() * svd.matrixV().transpose();
}

}  // namespace starfix
