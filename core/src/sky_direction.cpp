#include "starfix/core/sky_direction.hpp"

#include <algorithm>
#include <cmath>

#include "starfix/core/units.hpp"

namespace starfix {

Vec3 direction_from_radec(double ra_rad, double dec_rad) {
  const double cd = std::cos(dec_rad);
  return {cd * std::cos(ra_rad), cd * std::sin(ra_rad), std::sin(dec_rad)};
}
double ra_rad_of(const Vec3& u) {
  const double a = std::atan2(u.y(), u.x());
  return a < 0.0 ? a + 2.0 * std::numbers::pi : a;
}
double dec_rad_of(const Vec3& u) {
  return std::asin(std::clamp(u.z(), -1.0, 1.0));
}
double ra_deg_of(const Vec3& u) {
  const double a = std::atan2(u.y(), u.x()) * kRadToDeg;
  return a < 0.0 ? a + 360.0 : a;
}
double dec_deg_of(const Vec3& u) {
  return std::asin(std::clamp(u.z(), -1.0, 1.0)) * kRadToDeg;
}

}  // namespace starfix
