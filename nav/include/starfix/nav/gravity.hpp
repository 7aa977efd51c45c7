#pragma once
// Gravity of the Earth to J2 in the inertial frame i (models.md section 2, paper eq. 1), with the J2 axis along a
// given pole (the Earth's pole of date in i; the J2000 z-axis differs from it by 0.08 deg in 2015).
#include "starfix/core/earth.hpp"

namespace starfix::nav {

struct GravityModel {
  double mu = kMuEarth;
  double j2 = kJ2;
  double r_e_m = wgs84::kA;
  Vec3 pole_i = Vec3::UnitZ();

  // g(r) = -mu/r^3 [ r + J2 (R_e/r)^2 (1.5 r - 7.5 (z/r)^2 r + 3 z p) ], z = p . r
  // (with p = z-axis this is the paper's diag(1.5, 1.5, 4.5) form).
  Vec3 acceleration(const Vec3& r_i) const;
  // G = dg/dr (symmetric).
  Mat3 gradient(const Vec3& r_i) const;
};

}  // namespace starfix::nav
