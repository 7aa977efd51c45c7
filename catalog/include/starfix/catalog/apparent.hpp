#pragma once
// Apparent places: the direction in which an observer at an epoch, moving with a velocity in the inertial frame,
// sees a catalogue star. Proper motion (linear space motion, zero radial velocity) and parallax to the epoch,
// then relativistic stellar aberration from the Earth's barycentric velocity plus the observer's geocentric
// velocity. The renderer draws these directions and the identifier predicts them: one function serves both.
// Light deflection by the Sun (< 0.01" more than 45 deg from it) is neglected.
#include "starfix/catalog/catalog.hpp"
#include "starfix/core/rotation.hpp"
#include "starfix/core/time.hpp"

namespace starfix::catalog {

// A star reduced to what apparent places need, in radians and unit vectors (precomputed once per catalogue).
struct StarMotion {
  Vec3 p0 = Vec3::UnitX();        // unit vector at the reference epoch (ICRS)
  Vec3 pm_rad_yr = Vec3::Zero();  // dp/dt on the sky, rad/yr (perpendicular to p0)
  double parallax_rad = 0.0;
  double epoch_jyear = 2000.0;
};
StarMotion star_motion(const CatalogStar& s);
Vec3 unit_vector(double ra_rad, double dec_rad);

// Observer state for one epoch; the Earth's barycentric state comes from ERFA (eraEpv00).
class ApparentPlace {
 public:
  // v_obs_i: the observer's velocity relative to the geocentre (inertial axes, m/s); r_obs_i its geocentric
  // position (m), which matters only for parallax.
  ApparentPlace(const Epoch& epoch, const Vec3& v_obs_i = Vec3::Zero(), const Vec3& r_obs_i = Vec3::Zero());

  // Catalogue direction moved to the epoch (proper motion and parallax), before aberration ("natural" direction).
  Vec3 astrometric(const StarMotion& s) const;
  // The apparent direction: astrometric + aberration.
  Vec3 apparent(const StarMotion& s) const { return aberrate(astrometric(s)); }
  // Relativistic aberration of a natural direction p (unit vector) for the total observer velocity.
  Vec3 aberrate(const Vec3& p) const;

  double julian_year() const { return jyear_; }
  const Vec3& velocity_bcrs_mps() const { return v_total_; }
  // Largest angle by which apparent() can differ from the catalogue position, for padding index queries.
  double max_shift_rad(double max_pm_rad_yr, double max_epoch_offset_yr, double max_parallax_rad) const;

 private:
  double jyear_ = 2000.0;
  Vec3 v_total_ = Vec3::Zero();   // m/s
  Vec3 beta_ = Vec3::Zero();      // v/c
  double bm1_ = 1.0;              // sqrt(1 - |beta|^2)
  Vec3 r_obs_au_ = Vec3::Zero();  // barycentric observer position, au
};

}  // namespace starfix::catalog
