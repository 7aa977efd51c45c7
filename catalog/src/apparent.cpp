#include "starfix/catalog/apparent.hpp"

#include <erfa.h>

#include <cmath>
#include <numbers>

#include "starfix/core/earth.hpp"
#include "starfix/core/sky_direction.hpp"
#include "starfix/core/units.hpp"

namespace starfix::catalog {

Vec3 unit_vector(double ra_rad, double dec_rad) {
  return direction_from_radec(ra_rad, dec_rad);
}

StarMotion star_motion(const CatalogStar& s) {
  const double a = s.ra_deg * kDeg;
  const double d = s.dec_deg * kDeg;
  const Vec3 e_ra(-std::sin(a), std::cos(a), 0.0);                                        // towards increasing RA
  const Vec3 e_dec(-std::sin(d) * std::cos(a), -std::sin(d) * std::sin(a), std::cos(d));  // towards north
  StarMotion m;
  m.p0 = unit_vector(a, d);
  m.pm_rad_yr = (s.pmra_cosdec_mas_yr * e_ra + s.pmdec_mas_yr * e_dec) * kMasToRad;
  m.parallax_rad = s.parallax_mas * kMasToRad;
  m.epoch_jyear = s.epoch_jyear;
  return m;
}

ApparentPlace::ApparentPlace(const Epoch& epoch, const Vec3& v_obs_i, const Vec3& r_obs_i) {
  jyear_ = epoch.julian_year_tt();
  const JulianDate tdb = epoch.tdb();
  double pvh[2][3], pvb[2][3];
  eraEpv00(tdb.jd1, tdb.jd2, pvh, pvb);
  const Vec3 v_earth = Vec3(pvb[1][0], pvb[1][1], pvb[1][2]) * (kAuM / kSecondsPerDay);
  v_total_ = v_earth + v_obs_i;
  beta_ = v_total_ / kSpeedOfLight;
  bm1_ = std::sqrt(1.0 - beta_.squaredNorm());
  r_obs_au_ = Vec3(pvb[0][0], pvb[0][1], pvb[0][2]) + r_obs_i / kAuM;
}

Vec3 ApparentPlace::astrometric(const StarMotion& s) const {
  // Straight-line space motion with zero radial velocity: the direction of p0 + t*pm (the distance cancels);
  // parallax: the star at distance 1/parallax (au) seen from the observer's barycentric position.
  const double dt_yr = jyear_ - s.epoch_jyear;
  return (s.p0 + dt_yr * s.pm_rad_yr - s.parallax_rad * r_obs_au_).normalized();
}

Vec3 ApparentPlace::aberrate(const Vec3& p) const {
  // The Lorentz transformation of a direction (as eraAb, without its 1e-12 rad solar term).
  const double pdv = p.dot(beta_);
  const double w1 = 1.0 + pdv / (1.0 + bm1_);
  return (bm1_ * p + w1 * beta_).normalized();
}

double ApparentPlace::max_shift_rad(double max_pm_rad_yr, double max_epoch_offset_yr, double max_parallax_rad) const {
  const double aberration = beta_.norm() * 1.001 + 1e-12;
  return aberration + max_pm_rad_yr * max_epoch_offset_yr + max_parallax_rad * (r_obs_au_.norm() + 1e-3) + 1e-9;
}

}  // namespace starfix::catalog
