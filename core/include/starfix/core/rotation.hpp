#pragma once
// Rotations. Notation (docs/conventions.md): C_a_b maps a vector resolved in frame b into frame a,
// v_a = C_a_b * v_b, so C_a_b * C_b_c == C_a_c. q_a_b is the same rotation as a Hamilton unit quaternion
// (Eigen::Quaterniond, storage x,y,z,w; files that store w first say so). Rotation vectors phi are the
// axis-angle of C_a_b: C_a_b = exp([phi x]).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace starfix {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// [v x]: skew(a) * b == a.cross(b).
Mat3 skew(const Vec3& v);

// Inverse of skew for (near-)skew matrices: the axial vector of (M - M^T)/2.
Vec3 unskew(const Mat3& M);

// Rotation vector -> DCM and quaternion (exact; a Taylor series near zero keeps full precision).
Mat3 dcm_from_rotvec(const Vec3& phi);
Quat quat_from_rotvec(const Vec3& phi);

// DCM / quaternion -> rotation vector, |phi| <= pi.
Vec3 rotvec_from_dcm(const Mat3& C);
Vec3 rotvec_from_quat(const Quat& q);

Quat quat_from_dcm(const Mat3& C);  // normalised, with w >= 0
inline Mat3 dcm_from_quat(const Quat& q) {
  return q.normalized().toRotationMatrix();
}

// 3-2-1 Euler angles (the paper's convention): a frame b obtained from a by yaw psi about z_a, then pitch theta
// about the new y, then roll phi about the new x. C_a_b = Rz(yaw) * Ry(pitch) * Rx(roll).
struct Euler321 {
  double roll = 0.0;   // rad
  double pitch = 0.0;  // rad, |pitch| < pi/2 away from gimbal lock
  double yaw = 0.0;    // rad
};
Mat3 dcm_from_euler321(const Euler321& e);
Euler321 euler321_from_dcm(const Mat3& C_a_b);

// Angle of the rotation C_a_b^T * C_a_b' between two attitudes (rad), insensitive to the sign of quaternions.
double rotation_angle_between(const Quat& q1, const Quat& q2);

// Re-orthonormalise a DCM that has drifted (nearest orthogonal matrix in the Frobenius sense: U V^T of its SVD).
Mat3 orthonormalize(const Mat3& C);

// The proper rotation nearest to M in the Frobenius sense, U diag(1, 1, det U det V) V^T of M's SVD: Wahba's problem's
// solution for its attitude profile matrix (Markley 1988). Here so that the project instantiates one 3x3 SVD.
Mat3 nearest_rotation(const Mat3& M);

}  // namespace starfix
