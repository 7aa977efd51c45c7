#include "starfix/catalog/apparent.hpp"

#include <erfa.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "starfix/core/earth.hpp"
#include "starfix/core/units.hpp"

namespace starfix::catalog {
namespace {

constexpr double kMas = kArcsec / 1000.0;

double angle(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

const Epoch kEpoch2015 = Epoch::parse_utc("2015-01-01T00:00:00");

TEST(ApparentPlace, ProperMotionAndParallaxAgreeWithErfaPmpx) {
  // eraPmpx applies proper motion over an interval and parallax for an observer's barycentric position. It also
  // shifts the interval by the light time across the observer's offset from the barycentre (<= 500 s, i.e.
  // <= 0.08 mas for the fastest stars), which starfix neglects: hence 0.1 mas.
  const ApparentPlace ap(kEpoch2015);
  const JulianDate tdb = kEpoch2015.tdb();
  double pvh[2][3], pvb[2][3];
  eraEpv00(tdb.jd1, tdb.jd2, pvh, pvb);
  const CatalogStar stars[] = {
      {1, 101.28715533, -16.71611586, 2000.0, -546.01, -1223.08, 379.21, -1.44, 0.0},  // Sirius
      {2, 316.7247, 38.7494, 2000.0, 4107.4, 3143.7, 287.1, 5.2, 1.1},                 // 61 Cyg A (fast)
      {3, 37.9546, 89.2641, 2000.0, 44.22, -11.74, 7.56, 1.97, 0.6},                   // Polaris (pole)
      {4, 200.0, 0.0, 1991.25, 100.0, -50.0, 0.0, 6.0, 0.0},                           // Hipparcos epoch
  };
  for (const auto& s : stars) {
    const double dt_yr = ap.julian_year() - s.epoch_jyear;
    const double ra = s.ra_deg * kDeg, dec = s.dec_deg * kDeg;
    double pco[3];
    eraPmpx(ra, dec, s.pmra_cosdec_mas_yr * kMas / std::cos(dec), s.pmdec_mas_yr * kMas, s.parallax_mas / 1000.0, 0.0,
            dt_yr, pvb[0], pco);
    const Vec3 expected = Vec3(pco[0], pco[1], pco[2]).normalized();
    EXPECT_LT(angle(ap.astrometric(star_motion(s)), expected), 0.1 * kMas) << s.id;
  }
}

TEST(ApparentPlace, ProperMotionAgreesWithErfaPmsafe) {
  // eraPmsafe propagates the full space motion (with light-time terms): the linear model is within 0.05 mas
  // over 15 years for zero radial velocity, parallax aside.
  const CatalogStar s{2, 316.7247, 38.7494, 2000.0, 4107.4, 3143.7, 287.1, 5.2, 1.1};
  const JulianDate tt = kEpoch2015.tt();
  double ra2 = 0, dec2 = 0, pmr2 = 0, pmd2 = 0, px2 = 0, rv2 = 0;
  const double dec = s.dec_deg * kDeg;
  ASSERT_EQ(
      eraPmsafe(s.ra_deg * kDeg, dec, s.pmra_cosdec_mas_yr * kMas / std::cos(dec), s.pmdec_mas_yr * kMas,
                s.parallax_mas / 1000.0, 0.0, kJ2000Jd, 0.0, tt.jd1, tt.jd2, &ra2, &dec2, &pmr2, &pmd2, &px2, &rv2),
      0);
  StarMotion m = star_motion(s);
  m.parallax_rad = 0.0;  // eraPmsafe does not apply parallax
  const double moved = angle(m.p0, ApparentPlace(kEpoch2015).astrometric(m));
  EXPECT_NEAR(moved / kArcsec, 5.1724 * 15.0, 0.1);  // |pm| = 5.17"/yr for 15 years
  EXPECT_LT(angle(ApparentPlace(kEpoch2015).astrometric(m), unit_vector(ra2, dec2)), 0.05 * kMas);
}

TEST(ApparentPlace, AberrationAgreesWithErfaAb) {
  const Vec3 v_obs(3000.0, -6000.0, 1500.0);
  const ApparentPlace ap(kEpoch2015, v_obs);
  const Vec3 beta = ap.velocity_bcrs_mps() / kSpeedOfLight;
  double v[3] = {beta.x(), beta.y(), beta.z()};
  const double bm1 = std::sqrt(1.0 - beta.squaredNorm());
  for (double ra = 0.0; ra < 360.0; ra += 37.0) {
    for (double dec = -80.0; dec <= 80.0; dec += 40.0) {
      const Vec3 p = unit_vector(ra * kDeg, dec * kDeg);
      double pnat[3] = {p.x(), p.y(), p.z()}, ppr[3];
      eraAb(pnat, v, 1.0, bm1, ppr);
      EXPECT_LT(angle(ap.aberrate(p), Vec3(ppr[0], ppr[1], ppr[2])), 1e-6 * kArcsec);
    }
  }
}

TEST(ApparentPlace, AnnualAberrationIs20p5ArcsecAcrossAndZeroAlong) {
  const ApparentPlace ap(kEpoch2015);
  const Vec3 v_hat = ap.velocity_bcrs_mps().normalized();
  const Vec3 across = v_hat.unitOrthogonal();
  const double v = ap.velocity_bcrs_mps().norm();
  // Perpendicular to the velocity the shift is asin(v/c): 20.8" near perihelion (20.5" on average).
  EXPECT_NEAR(angle(across, ap.aberrate(across)) / kArcsec, std::asin(v / kSpeedOfLight) / kArcsec, 1e-6);
  EXPECT_NEAR(angle(across, ap.aberrate(across)) / kArcsec, 20.8, 0.15);
  EXPECT_LT(angle(v_hat, ap.aberrate(v_hat)), 1e-12);
  EXPECT_LT(angle(-v_hat, ap.aberrate(-v_hat)), 1e-12);
  // Stars are displaced towards the apex of the motion.
  EXPECT_GT(ap.aberrate(across).dot(v_hat), 0.0);
}

TEST(ApparentPlace, ObserverVelocityAddsVOverC) {
  const ApparentPlace still(kEpoch2015);
  const Vec3 v_earth = still.velocity_bcrs_mps();
  const Vec3 v_obs = v_earth.unitOrthogonal() * 7000.0;  // 7 km/s across the Earth's motion
  const ApparentPlace moving(kEpoch2015, v_obs);
  // Along the Earth's motion, annual aberration vanishes and the vehicle's adds v/c = 4.8".
  const Vec3 along_earth = v_earth.normalized();
  const double shift = angle(moving.aberrate(along_earth), along_earth);
  EXPECT_NEAR(shift / kArcsec, 7000.0 / kSpeedOfLight / kArcsec, 0.01);
  EXPECT_NEAR(shift / kArcsec, 4.816, 0.01);
}

TEST(ApparentPlace, MaxShiftBoundsTheActualShift) {
  const ApparentPlace ap(kEpoch2015, Vec3(7000.0, 0, 0));
  const CatalogStar s{2, 316.7247, 38.7494, 2000.0, 4107.4, 3143.7, 287.1, 5.2, 1.1};
  const StarMotion m = star_motion(s);
  EXPECT_LT(angle(m.p0, ap.apparent(m)), ap.max_shift_rad(m.pm_rad_yr.norm(), 15.0, m.parallax_rad));
}

}  // namespace
}  // namespace starfix::catalog
