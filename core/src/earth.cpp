#include "starfix/core/earth.hpp"

#include <erfa.h>

#include <sstream>
#include <stdexcept>

namespace starfix {

std::string observer_state_problem(const Vec3& r_i, const Vec3& v_i) {
  std::ostringstream os;
  os.precision(6);
  if (!r_i.allFinite() || !v_i.allFinite()) return "position or velocity is not finite";
  if (r_i.norm() > kAuM) {
    os << "position " << r_i.norm() << " m from the geocentre is beyond 1 au (the Earth, refraction and aberration "
       << "models are geocentric)";
    return os.str();
  }
  if (v_i.norm() >= kSpeedOfLight) {
    os << "velocity " << v_i.norm() << " m/s is not below the speed of light";
    return os.str();
  }
  return "";
}

Vec3 ecef_from_geodetic(const Geodetic& g) {
  double xyz[3];
  if (eraGd2gce(wgs84::kA, wgs84::kF, g.lon_rad, g.lat_rad, g.h_m, xyz) != 0) {
    throw std::invalid_argument("ecef_from_geodetic: invalid geodetic coordinates");
  }
  return {xyz[0], xyz[1], xyz[2]};
}

Geodetic geodetic_from_ecef(const Vec3& r_e) {
  double xyz[3] = {r_e.x(), r_e.y(), r_e.z()};
  Geodetic g;
  if (eraGc2gde(wgs84::kA, wgs84::kF, xyz, &g.lon_rad, &g.lat_rad, &g.h_m) != 0) {
    throw std::invalid_argument("geodetic_from_ecef: ERFA eraGc2gde failed");
  }
  return g;
}

Mat3 C_e_i(const Epoch& t) {
  const JulianDate tt = t.tt();
  const JulianDate ut1 = t.ut1();
  double rc2t[3][3];
  eraC2t06a(tt.jd1, tt.jd2, ut1.jd1, ut1.jd2, 0.0, 0.0, rc2t);
  Mat3 C;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) C(r, c) = rc2t[r][c];
  return C;
}

InertialState inertial_state_of_fixed_point(const Vec3& r_e, const Epoch& t) {
  const Mat3 C = C_i_e(t);
  // Precession-nutation rates are ~1e-11 rad/s: the spin term alone is exact to ~1e-6 m/s.
  return {C * r_e, C * w_ie_e().cross(r_e)};
}

Vec3 earth_barycentric_velocity(const Epoch& t) {
  const JulianDate tdb = t.tdb();
  double pvh[2][3], pvb[2][3];
  eraEpv00(tdb.jd1, tdb.jd2, pvh, pvb);
  constexpr double kAuPerDayToMps = kAuM / kSecondsPerDay;
  return Vec3(pvb[1][0], pvb[1][1], pvb[1][2]) * kAuPerDayToMps;
}

}  // namespace starfix
