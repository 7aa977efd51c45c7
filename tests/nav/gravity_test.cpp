// Gravity and its gradient: the gradient against central differences of g, the J2 form against the paper's
// diag(1.5, 1.5, 4.5) expression and its explicit gradient (models.md section 2), and the central term alone.
#include "starfix/nav/gravity.hpp"

#include <gtest/gtest.h>

namespace starfix::nav {
namespace {

// The paper's formula with the pole along z, written out independently.
Vec3 paper_gravity(const Vec3& r) {
  const double rn = r.norm(), k = kJ2 * std::pow(wgs84::kA / rn, 2), zr2 = std::pow(r.z() / rn, 2);
  const Vec3 c(1.5, 1.5, 4.5);
  return -kMuEarth / std::pow(rn, 3) * (r + k * (c.cwiseProduct(r) - 7.5 * zr2 * r));
}

// models.md's explicit J2 gradient terms (pole along z).
Mat3 paper_gradient(const Vec3& r) {
  const double x = r.x(), y = r.y(), z = r.z(), rn = r.norm();
  const double r5 = std::pow(rn, -5), r7 = std::pow(rn, -7), r9 = std::pow(rn, -9);
  Mat3 G = kMuEarth / std::pow(rn, 3) * (3.0 * r.normalized() * r.normalized().transpose() - Mat3::Identity());
  const double a = -1.5 * kMuEarth * kJ2 * wgs84::kA * wgs84::kA;
  G(0, 0) += a * (r5 - 5 * (x * x + z * z) * r7 + 35 * x * x * z * z * r9);
  G(1, 1) += a * (r5 - 5 * (y * y + z * z) * r7 + 35 * y * y * z * z * r9);
  G(2, 2) += a * (3 * r5 - 30 * z * z * r7 + 35 * std::pow(z, 4) * r9);
  const double gxy = a * (-5 * x * y * r7 + 35 * x * y * z * z * r9);
  const double gxz = a * (-15 * x * z * r7 + 35 * x * std::pow(z, 3) * r9);
  const double gyz = a * (-15 * y * z * r7 + 35 * y * std::pow(z, 3) * r9);
  G(0, 1) += gxy, G(1, 0) += gxy, G(0, 2) += gxz, G(2, 0) += gxz, G(1, 2) += gyz, G(2, 1) += gyz;
  return G;
}

const Vec3 kPoints[] = {{7.0e6, 0.0, 0.0}, {4.1e6, -3.3e6, 4.9e6}, {-2.0e6, 6.1e6, -5.5e6}, {1.0e5, 2.0e5, 8.4e6}};

TEST(Gravity, MatchesThePapersJ2FormWithThePoleAlongZ) {
  const GravityModel g;
  for (const Vec3& r : kPoints)
    EXPECT_LT((g.acceleration(r) - paper_gravity(r)).norm(), 1e-12 * paper_gravity(r).norm());
}

TEST(Gravity, SurfaceValuesAreTheKnownOnes) {
  const GravityModel g;
  // Equator: mu/a^2 (1 + 1.5 J2) = 9.8143 m/s^2 (no rotation); pole at the same radius: mu/a^2 (1 - 3 J2).
  EXPECT_NEAR(g.acceleration({wgs84::kA, 0, 0}).norm(), kMuEarth / std::pow(wgs84::kA, 2) * (1 + 1.5 * kJ2), 1e-9);
  EXPECT_NEAR(g.acceleration({0, 0, wgs84::kA}).norm(), kMuEarth / std::pow(wgs84::kA, 2) * (1 - 3 * kJ2), 1e-9);
}

TEST(Gravity, GradientMatchesCentralDifferencesForAnyPole) {
  GravityModel g;
  g.pole_i = Vec3(0.0012, -0.0008, 1.0).normalized();  // a tilted pole, as of date in J2000 axes
  for (const Vec3& r : kPoints) {
    const Mat3 G = g.gradient(r);
    Mat3 fd;
    const double h = 10.0;
    for (int j = 0; j < 3; ++j) {
      Vec3 dr = Vec3::Zero();
      dr(j) = h;
      fd.col(j) = (g.acceleration(r + dr) - g.acceleration(r - dr)) / (2 * h);
    }
    EXPECT_LT((G - fd).norm(), 1e-7 * G.norm()) << r.transpose();
    EXPECT_LT((G - G.transpose()).norm(), 1e-12 * G.norm());
  }
}

TEST(Gravity, GradientMatchesThePapersExplicitTerms) {
  const GravityModel g;
  for (const Vec3& r : kPoints) EXPECT_LT((g.gradient(r) - paper_gradient(r)).norm(), 1e-10 * g.gradient(r).norm());
}

}  // namespace
}  // namespace starfix::nav
