#pragma once
// The Earth: WGS84 shape, gravity constants (the paper's), geodetic <-> Earth-fixed, and the orientation of the
// Earth-fixed frame e (ITRS, polar motion zero) in the inertial frame i (GCRS axes, Earth-centred) from ERFA's
// IAU 2006/2000A precession-nutation and the Earth rotation angle.
#include <string>

#include "starfix/core/rotation.hpp"
#include "starfix/core/time.hpp"

namespace starfix {

namespace wgs84 {
inline constexpr double kA = 6378137.0;            // semi-major axis, m
inline constexpr double kF = 1.0 / 298.257223563;  // flattening
inline constexpr double kB = kA * (1.0 - kF);      // semi-minor axis, m
inline constexpr double kE2 = kF * (2.0 - kF);     // first eccentricity squared
inline constexpr double kOmegaIe = 7.292115e-5;    // Earth rotation rate, rad/s
}  // namespace wgs84

inline constexpr double kMuEarth = 3.986004418e14;    // m^3/s^2 (paper)
inline constexpr double kJ2 = 1.082627e-3;            // (paper)
inline constexpr double kSpeedOfLight = 299792458.0;  // m/s
inline constexpr double kAuM = 149597870700.0;        // m

struct Geodetic {
  double lat_rad = 0.0;
  double lon_rad = 0.0;
  double h_m = 0.0;
};

// Why an observer's geocentric inertial position (m) and velocity (m/s) have no physical meaning for a star sensor,
// or empty: non-finite, beyond 1 au of the geocentre (the Earth, refraction and aberration models are geocentric),
// or at or above the speed of light (aberration would be undefined).
std::string observer_state_problem(const Vec3& r_i, const Vec3& v_i);

Vec3 ecef_from_geodetic(const Geodetic& g);  // r_e, m
Geodetic geodetic_from_ecef(const Vec3& r_e);

// C_e_i: inertial (GCRS axes) -> Earth-fixed at the epoch (eraC2t06a with UT1 = UTC, no polar motion).
Mat3 C_e_i(const Epoch& t);
inline Mat3 C_i_e(const Epoch& t) {
  return C_e_i(t).transpose();
}

// The Earth's angular velocity w_ie_e (along the e-frame pole).
inline Vec3 w_ie_e() {
  return Vec3(0.0, 0.0, wgs84::kOmegaIe);
}

// Position and velocity in i of a point fixed on the Earth (velocity from the Earth's spin).
struct InertialState {
  Vec3 r_i = Vec3::Zero();
  Vec3 v_i = Vec3::Zero();
};
InertialState inertial_state_of_fixed_point(const Vec3& r_e, const Epoch& t);

// The Earth's barycentric velocity (BCRS, m/s), for annual aberration (eraEpv00).
Vec3 earth_barycentric_velocity(const Epoch& t);

}  // namespace starfix
