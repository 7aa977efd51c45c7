#pragma once
// Right ascension and declination of a unit direction (any frame whose z is the pole: ICRS, J2000), the one
// conversion of the project. RA in [0, 2 pi) (or [0, 360) degrees), Dec clamped against rounding past the poles.
#include "starfix/core/rotation.hpp"

namespace starfix {

Vec3 direction_from_radec(double ra_rad, double dec_rad);
double ra_rad_of(const Vec3& u);
double dec_rad_of(const Vec3& u);
// The same in degrees, as catalogues, WCS headers and CSV files give them.
double ra_deg_of(const Vec3& u);
double dec_deg_of(const Vec3& u);

}  // namespace starfix
