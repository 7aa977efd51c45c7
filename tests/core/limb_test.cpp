#include "starfix/core/limb.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "starfix/core/earth.hpp"
#include "starfix/core/units.hpp"

namespace starfix {
namespace {

const Epoch kT = Epoch::parse_utc("2015-01-01T00:00:00");

// Lowest geodetic height along the ray by brute force (10 m steps around the minimum of a coarse scan).
double brute_force_height(const Vec3& r_i, const Vec3& u_i, const Mat3& C_e_i) {
  const Vec3 r = C_e_i * r_i, u = C_e_i * u_i;
  double best = INFINITY, best_s = 0;
  for (double s = 0; s < 8.0e6; s += 1000.0) {
    const double h = geodetic_from_ecef(r + s * u).h_m;
    if (h < best) best = h, best_s = s;
  }
  for (double s = std::max(0.0, best_s - 1000.0); s < best_s + 1000.0; s += 10.0) {
    best = std::min(best, geodetic_from_ecef(r + s * u).h_m);
  }
  return best;
}

TEST(Limb, TangentHeightAgreesWithBruteForceOnTheEllipsoid) {
  const Mat3 C = C_e_i(kT);
  std::mt19937_64 rng(91);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 r = Vec3(n01(rng), n01(rng), n01(rng)).normalized() * (wgs84::kA + 1.0e6);
    // A direction that grazes at 0-80 km: tilt the horizontal direction down by the dip angle.
    const Vec3 horiz = r.normalized().unitOrthogonal();
    const double target = 80e3 * (trial % 5) / 4.0;
    const double dip = std::acos((wgs84::kA - 10e3 + target) / r.norm());
    const Vec3 u = (std::cos(dip) * horiz - std::sin(dip) * r.normalized()).normalized();
    const TangentPoint tp = tangent_point(r, u, C);
    EXPECT_TRUE(tp.ahead);
    EXPECT_NEAR(tp.height_m, brute_force_height(r, u, C), 2.0);
    // The lowest point to better than 0.5 m along the ray: the heights half a metre either side are higher.
    const Vec3 r_e = C * r, u_e = C * u, p_e = C * tp.r_i;
    EXPECT_NEAR((p_e - r_e).norm(), tp.s_m, 1e-6);
    EXPECT_GT(geodetic_from_ecef(p_e - 0.5 * u_e).h_m, tp.height_m);
    EXPECT_GT(geodetic_from_ecef(p_e + 0.5 * u_e).h_m, tp.height_m);
    EXPECT_NEAR(tp.local_radius_m, (C * tp.r_i).norm() - tp.height_m, 200.0);  // radius below vs distance
  }
}

TEST(Limb, OccultationEdgeCases) {
  const Mat3 C = C_e_i(kT);
  const Vec3 r(wgs84::kA + 1.0e6, 0, 0);
  EXPECT_TRUE(ray_hits_earth(r, -r.normalized(), C));    // straight down
  EXPECT_FALSE(ray_hits_earth(r, r.normalized(), C));    // straight up
  EXPECT_FALSE(ray_hits_earth(r, Vec3(0, 1, 0), C));     // horizontal from 1000 km
  EXPECT_FALSE(ray_hits_earth(-r, -r.normalized(), C));  // the Earth is behind
  // Just above and just below the limb agree with the tangent height's sign.
  const TangentPoint up = tangent_point(r, Eigen::AngleAxisd(-0.5, Vec3::UnitZ()) * Vec3(0, 1, 0), C);
  EXPECT_EQ(up.height_m <= 0.0, ray_hits_earth(r, Eigen::AngleAxisd(-0.5, Vec3::UnitZ()) * Vec3(0, 1, 0), C));
  const TangentPoint climbing = tangent_point(r, Vec3(1, 0.2, 0).normalized(), C);
  EXPECT_FALSE(climbing.ahead);
  EXPECT_NEAR(climbing.height_m, 1.0e6, 30e3);
}

TEST(Limb, RefractedStarIsRaisedByRAndPassesAtTheApparentHeight) {
  const Mat3 C = C_e_i(kT);
  const RefractionTable table;
  const Vec3 r(0, wgs84::kA + 1.0e6, 0);
  for (double straight_km : {-20.0, 0.0, 15.0, 30.0, 45.0}) {
    const Vec3 horiz = Vec3::UnitX();
    const double dip = std::acos((wgs84::kA + straight_km * 1e3) / r.norm());
    const Vec3 u = (std::cos(dip) * horiz - std::sin(dip) * r.normalized()).normalized();
    const RefractedStar s = refract_star(r, u, C, table);
    ASSERT_TRUE(s.grazing);
    ASSERT_TRUE(s.visible) << straight_km;
    EXPECT_NEAR(std::acos(std::clamp(s.u_obs_i.dot(u), -1.0, 1.0)) / kArcsec, s.bending_rad / kArcsec, 0.01);
    EXPECT_NEAR(tangent_point(r, s.u_obs_i, C).height_m, s.apparent_height_m, 2.0);
    // Raised: the apparent direction passes higher than the straight line to the star.
    EXPECT_GT(tangent_point(r, s.u_obs_i, C).height_m, tangent_point(r, u, C).height_m);
    EXPECT_GT(s.attenuation, 0.0);
    EXPECT_LT(s.attenuation, 1.0);
  }
  // A star far behind the Earth is occulted; one well above the atmosphere is not refracted.
  const RefractedStar behind = refract_star(r, -r.normalized(), C, table);
  EXPECT_FALSE(behind.grazing && behind.visible);
  const RefractedStar high = refract_star(r, Vec3(1, 0.5, 0).normalized(), C, table);
  EXPECT_FALSE(high.grazing);
}

}  // namespace
}  // namespace starfix
