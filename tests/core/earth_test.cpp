#include "starfix/core/earth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "starfix/core/units.hpp"

namespace starfix {
namespace {

// Passive rotation of coordinate axes by angle a about axis k (the astronomers' R_k(a)).
Mat3 R1(double a) {
  return Eigen::AngleAxisd(-a, Vec3::UnitX()).toRotationMatrix();
}
Mat3 R2(double a) {
  return Eigen::AngleAxisd(-a, Vec3::UnitY()).toRotationMatrix();
}
Mat3 R3(double a) {
  return Eigen::AngleAxisd(-a, Vec3::UnitZ()).toRotationMatrix();
}

TEST(Earth, GeodeticClosedForm) {
  const double lat = 40.0 * kDeg, lon = 116.0 * kDeg, h = 1234.5;
  const double N = wgs84::kA / std::sqrt(1.0 - wgs84::kE2 * std::sin(lat) * std::sin(lat));
  const Vec3 expected((N + h) * std::cos(lat) * std::cos(lon), (N + h) * std::cos(lat) * std::sin(lon),
                      (N * (1.0 - wgs84::kE2) + h) * std::sin(lat));
  EXPECT_LT((ecef_from_geodetic({lat, lon, h}) - expected).norm(), 1e-6);
  EXPECT_LT((ecef_from_geodetic({0, 0, 0}) - Vec3(wgs84::kA, 0, 0)).norm(), 1e-6);
  EXPECT_LT((ecef_from_geodetic({90 * kDeg, 0, 0}) - Vec3(0, 0, wgs84::kB)).norm(), 1e-6);
}

TEST(Earth, GeodeticRoundTrip) {
  for (double lat = -89.0; lat <= 89.0; lat += 7.3) {
    for (double h : {-100.0, 0.0, 2.0e4, 1.0e6}) {
      const Geodetic g{lat * kDeg, (lat * 3.1) * kDeg, h};
      const Geodetic back = geodetic_from_ecef(ecef_from_geodetic(g));
      EXPECT_NEAR(back.lat_rad, g.lat_rad, 1e-12);
      EXPECT_NEAR(std::remainder(back.lon_rad - g.lon_rad, 2 * std::numbers::pi), 0.0, 1e-12);
      EXPECT_NEAR(back.h_m, h, 1e-6);
    }
  }
}

class EarthOrientation2015 : public ::testing::Test {
 protected:
  const Epoch t = Epoch::parse_utc("2015-01-01T00:00:00");
  const Mat3 C = C_e_i(t);
  const double T = (t.tt().jd() - kJ2000Jd) / 36525.0;  // TT Julian centuries since J2000
};

TEST_F(EarthOrientation2015, IsARotation) {
  EXPECT_LT((C * C.transpose() - Mat3::Identity()).norm(), 1e-14);
  EXPECT_NEAR(C.determinant(), 1.0, 1e-14);
  EXPECT_LT((C_i_e(t) - C.transpose()).norm(), 1e-15);
}

TEST_F(EarthOrientation2015, PoleOfDateIsPrecessedByTheta) {
  // The Earth's pole of date, seen in the inertial frame, is tilted from the J2000 pole by the precession angle
  // theta_A = 2004.19" T (IAU 2006), i.e. ~300" = 0.083 deg by 2015, plus nutation (|d eps| < 9.3",
  // |d psi sin eps| < 7"). (The 0.2 deg often quoted is the accumulated precession in longitude, 50.3"/yr.)
  const double theta_A = (2004.191903 * T - 0.4294934 * T * T) * kArcsec;
  const Vec3 pole_i = C.transpose() * Vec3::UnitZ();
  const double tilt = std::acos(pole_i.z());
  EXPECT_NEAR(tilt / kArcsec, theta_A / kArcsec, 12.0);
  EXPECT_GT(tilt / kArcsec, 280.0);
}

TEST_F(EarthOrientation2015, AgreesWithIndependentIau1976PrecessionAndGmst) {
  // An independent C_e_i without nutation: R3(GMST) * R3(-z) R2(theta) R3(-zeta) (Lieske 1977, IAU 1982 GMST).
  // It differs from ERFA's IAU 2006/2000A by nutation (< ~20") and nothing else of this size.
  const double zeta = (2306.2181 * T + 0.30188 * T * T + 0.017998 * T * T * T) * kArcsec;
  const double z = (2306.2181 * T + 1.09468 * T * T + 0.018203 * T * T * T) * kArcsec;
  const double theta = (2004.3109 * T - 0.42665 * T * T - 0.041833 * T * T * T) * kArcsec;
  const double d_ut = t.ut1().jd() - kJ2000Jd;
  const double Tu = d_ut / 36525.0;
  const double gmst_deg = 280.46061837 + 360.98564736629 * d_ut + 0.000387933 * Tu * Tu - Tu * Tu * Tu / 38710000.0;
  const Mat3 approx = R3(gmst_deg * kDeg) * R3(-z) * R2(theta) * R3(-zeta);
  const double residual = Eigen::AngleAxisd(approx * C.transpose()).angle();
  EXPECT_LT(residual / kArcsec, 25.0);
  EXPECT_GT(residual / kArcsec, 0.5);  // nutation is really in ERFA's matrix
  (void)R1;
}

TEST_F(EarthOrientation2015, FixedPointVelocityMatchesFiniteDifference) {
  const Vec3 r_e = ecef_from_geodetic({40 * kDeg, 116 * kDeg, 0.0});
  const InertialState s = inertial_state_of_fixed_point(r_e, t);
  const Vec3 fd = (C_i_e(t.plus_seconds(1.0)) * r_e - C_i_e(t.plus_seconds(-1.0)) * r_e) / 2.0;
  EXPECT_LT((s.v_i - fd).norm(), 1e-4);
  EXPECT_NEAR(s.v_i.norm(), wgs84::kOmegaIe * std::hypot(r_e.x(), r_e.y()), 1e-6);
  EXPECT_NEAR(s.r_i.norm(), r_e.norm(), 1e-6);
}

TEST(Earth, BarycentricVelocityNearPerihelion) {
  // Early January the Earth is near perihelion: 30.29 km/s.
  const Vec3 v = earth_barycentric_velocity(Epoch::parse_utc("2015-01-01T00:00:00"));
  EXPECT_NEAR(v.norm(), 30.28e3, 0.1e3);
  const Vec3 v_july = earth_barycentric_velocity(Epoch::parse_utc("2015-07-04T00:00:00"));
  EXPECT_NEAR(v_july.norm(), 29.29e3, 0.1e3);
}

}  // namespace
}  // namespace starfix
