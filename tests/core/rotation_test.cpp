#include "starfix/core/rotation.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

namespace starfix {
namespace {

constexpr double kPi = std::numbers::pi;

Quat random_quat(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Quat q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized();
}

Vec3 random_rotvec(std::mt19937_64& rng, double max_angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, max_angle);
  return Vec3(n(rng), n(rng), n(rng)).normalized() * u(rng);
}

// q and -q are the same rotation (Ceres' IsNearQuaternion idea).
::testing::AssertionResult same_rotation(const Quat& a, const Quat& b, double tol) {
  const double d = std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
  if (d <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "quaternions differ by " << d;
}

TEST(Rotation, SkewIsCrossProduct) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n;
  for (int k = 0; k < 100; ++k) {
    const Vec3 a(n(rng), n(rng), n(rng)), b(n(rng), n(rng), n(rng));
    EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-14);
    EXPECT_LT((unskew(skew(a)) - a).norm(), 1e-15);
  }
}

TEST(Rotation, RotvecMatchesEigenAngleAxis) {
  std::mt19937_64 rng(2);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 phi = random_rotvec(rng, kPi);
    const Mat3 ref = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
    EXPECT_LT((dcm_from_rotvec(phi) - ref).norm(), 1e-14);
    EXPECT_LT((dcm_from_quat(quat_from_rotvec(phi)) - ref).norm(), 1e-14);
  }
}

TEST(Rotation, RoundTripsOverManySeeds) {
  for (std::uint64_t seed = 1; seed <= 24; ++seed) {
    std::mt19937_64 rng(seed);
    for (int k = 0; k < 200; ++k) {
      const Quat q = random_quat(rng);
      const Mat3 C = dcm_from_quat(q);
      EXPECT_TRUE(same_rotation(quat_from_dcm(C), q, 1e-14));
      const Vec3 phi = rotvec_from_quat(q);
      EXPECT_LE(phi.norm(), kPi + 1e-15);
      EXPECT_TRUE(same_rotation(quat_from_rotvec(phi), q, 1e-14));
      EXPECT_LT((dcm_from_rotvec(rotvec_from_dcm(C)) - C).norm(), 1e-13);
    }
  }
}

TEST(Rotation, SmallAnglesKeepFullPrecision) {
  for (double a : {1e-3, 1e-6, 1e-9, 1e-12, 0.0}) {
    const Vec3 phi = Vec3(1.0, -2.0, 0.5).normalized() * a;
    EXPECT_LT((rotvec_from_quat(quat_from_rotvec(phi)) - phi).norm(), 1e-15 * (1.0 + a));
    // First order: C = I + [phi x] (+ O(a^2)).
    EXPECT_LE((dcm_from_rotvec(phi) - (Mat3::Identity() + skew(phi))).norm(), a * a);
  }
}

TEST(Rotation, FrameChainingCancelsInnerIndices) {
  std::mt19937_64 rng(3);
  const Mat3 C_a_b = dcm_from_quat(random_quat(rng));
  const Mat3 C_b_c = dcm_from_quat(random_quat(rng));
  const Vec3 v_c(0.3, -1.2, 2.0);
  const Vec3 v_b = C_b_c * v_c;
  const Vec3 v_a = C_a_b * v_b;
  EXPECT_LT(((C_a_b * C_b_c) * v_c - v_a).norm(), 1e-14);
  // Quaternion composition follows the same order.
  const Quat q_a_b = quat_from_dcm(C_a_b), q_b_c = quat_from_dcm(C_b_c);
  EXPECT_LT((dcm_from_quat(q_a_b * q_b_c) - C_a_b * C_b_c).norm(), 1e-14);
  EXPECT_LT(((q_a_b * q_b_c) * v_c - v_a).norm(), 1e-14);
}

TEST(Rotation, NegatedQuaternionIsTheSameRotation) {
  std::mt19937_64 rng(4);
  for (int k = 0; k < 100; ++k) {
    const Quat q = random_quat(rng);
    Quat mq = q;
    mq.coeffs() = -q.coeffs();
    EXPECT_LT((dcm_from_quat(q) - dcm_from_quat(mq)).norm(), 1e-15);
    EXPECT_LT(rotation_angle_between(q, mq), 1e-15);
    EXPECT_LT((rotvec_from_quat(q) - rotvec_from_quat(mq)).norm(), 1e-13);
  }
}

TEST(Rotation, Euler321RoundTripAwayFromGimbalLock) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ang(-kPi, kPi), pitch(-0.49 * kPi, 0.49 * kPi);
  for (int k = 0; k < 1000; ++k) {
    const Euler321 e{ang(rng), pitch(rng), ang(rng)};
    const Euler321 back = euler321_from_dcm(dcm_from_euler321(e));
    EXPECT_NEAR(back.roll, e.roll, 1e-10);
    EXPECT_NEAR(back.pitch, e.pitch, 1e-10);
    EXPECT_NEAR(back.yaw, e.yaw, 1e-10);
  }
}

TEST(Rotation, Euler321IsYawThenPitchThenRoll) {
  // A pure yaw of 90 deg maps the body x axis onto the reference y axis.
  const Mat3 C_a_b = dcm_from_euler321({0.0, 0.0, kPi / 2});
  EXPECT_LT((C_a_b * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  // A pure pitch of +90 deg (about y) maps body x onto reference -z.
  const Mat3 C_pitch = dcm_from_euler321({0.0, kPi / 2 - 1e-12, 0.0});
  EXPECT_LT((C_pitch * Vec3::UnitX() + Vec3::UnitZ()).norm(), 1e-9);
}

TEST(Rotation, RotationAngleBetween) {
  const Quat q1 = quat_from_rotvec(Vec3(0.1, 0.2, -0.3));
  const Vec3 d(1e-7, -2e-7, 3e-7);
  const Quat q2 = q1 * quat_from_rotvec(d);
  EXPECT_NEAR(rotation_angle_between(q1, q2), d.norm(), 1e-15);
}

TEST(Rotation, OrthonormalizeRecoversRotation) {
  std::mt19937_64 rng(6);
  const Mat3 C = dcm_from_quat(random_quat(rng));
  Mat3 noisy = C;
  noisy(0, 1) += 1e-6;
  const Mat3 fixed = orthonormalize(noisy);
  EXPECT_LT((fixed * fixed.transpose() - Mat3::Identity()).norm(), 1e-14);
  EXPECT_NEAR(fixed.determinant(), 1.0, 1e-14);
  EXPECT_LT((fixed - C).norm(), 1e-6);
}

// The proper rotation nearest to a matrix: orthogonal with det +1, and no rotation near it comes closer in the
// Frobenius sense (equivalently none has a larger trace(M^T R)); for a matrix with det < 0 still a rotation, where
// orthonormalize returns the reflection.
TEST(Rotation, NearestRotationIsTheClosestProperRotation) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Mat3 M;
    for (int k = 0; k < 9; ++k) M(k / 3, k % 3) = n(rng);
    const Mat3 R = nearest_rotation(M);
    ASSERT_LT((R * R.transpose() - Mat3::Identity()).norm(), 1e-13);
    ASSERT_NEAR(R.determinant(), 1.0, 1e-13);
    const double best = (M - R).norm();
    for (int k = 0; k < 200; ++k) {
      const Mat3 Q = R * dcm_from_rotvec(random_rotvec(rng, 0.3));
      ASSERT_GE((M - Q).norm(), best - 1e-12) << "trial " << trial;
    }
    if (M.determinant() < 0.0) {
      EXPECT_NEAR(orthonormalize(M).determinant(), -1.0, 1e-13);
    }
  }
}

}  // namespace
}  // namespace starfix
