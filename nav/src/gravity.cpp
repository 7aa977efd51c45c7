#include "starfix/nav/gravity.hpp"

namespace starfix::nav {

Vec3 GravityModel::acceleration(const Vec3& r) const {
  const double r2 = r.squaredNorm(), rn = std::sqrt(r2), z = pole_i.dot(r);
  const double k = j2 * r_e_m * r_e_m / r2;
  return -mu / (r2 * rn) * (r + k * ((1.5 - 7.5 * z * z / r2) * r + 3.0 * z * pole_i));
}

Mat3 GravityModel::gradient(const Vec3& r) const {
  const double r2 = r.squaredNorm(), rn = std::sqrt(r2), z = pole_i.dot(r);
  const double r3 = r2 * rn, r5 = r3 * r2, r7 = r5 * r2, r9 = r7 * r2;
  const Mat3 I = Mat3::Identity();
  const Mat3 rr = r * r.transpose(), rp = r * pole_i.transpose(), pr = rp.transpose();
  const Mat3 central = I / r3 - 3.0 * rr / r5;
  // d/dr of r/r^5, z^2 r/r^7 and z p/r^5, term by term.
  const Mat3 d1 = I / r5 - 5.0 * rr / r7;
  const Mat3 d2 = z * z * I / r7 + 2.0 * z * rp / r7 - 7.0 * z * z * rr / r9;
  const Mat3 d3 = pole_i * pole_i.transpose() / r5 - 5.0 * z * pr / r7;
  return -mu * (central + j2 * r_e_m * r_e_m * (1.5 * d1 - 7.5 * d2 + 3.0 * d3));
}

}  // namespace starfix::nav
