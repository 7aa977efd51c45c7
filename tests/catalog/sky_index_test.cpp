#include "starfix/catalog/sky_index.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "starfix/core/units.hpp"

namespace starfix::catalog {
namespace {

// A synthetic sky: uniform on the sphere, with stars placed exactly at the poles and on RA = 0.
Catalog random_sky(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0), mag(-1.0, 8.0), pm(-300.0, 300.0);
  Catalog c;
  for (std::size_t k = 0; k < n; ++k) {
    CatalogStar s;
    s.id = static_cast<std::int64_t>(1000 + 3 * k);
    s.ra_deg = 360.0 * u01(rng);
    s.dec_deg = std::asin(2.0 * u01(rng) - 1.0) / kDeg;
    s.vmag = std::round(mag(rng) * 100.0) / 100.0;  // ties in magnitude happen, as in real catalogues
    s.pmra_cosdec_mas_yr = pm(rng);
    s.pmdec_mas_yr = pm(rng);
    s.parallax_mas = 10.0 * u01(rng);
    c.stars.push_back(s);
  }
  c.stars.push_back({1, 0.0, 90.0, 2000.0, 0, 0, 0, 3.0, 0});
  c.stars.push_back({2, 0.0, -90.0, 2000.0, 0, 0, 0, 3.0, 0});
  c.stars.push_back({3, 0.0, 0.0, 2000.0, 0, 0, 0, 3.0, 0});
  return c;
}

std::vector<std::int64_t> ids(const std::vector<FoundStar>& f) {
  std::vector<std::int64_t> out;
  for (const auto& s : f) out.push_back(s.id);
  return out;
}

// Brute force over all stars, same order rule: magnitude, then catalogue row.
template <class Inside>
std::vector<std::int64_t> brute_force(const Catalog& c, double mag_max, Inside&& inside) {
  std::vector<std::pair<std::pair<double, std::size_t>, std::int64_t>> hits;
  for (std::size_t k = 0; k < c.stars.size(); ++k) {
    const auto& s = c.stars[k];
    if (static_cast<float>(s.vmag) <= mag_max && inside(star_motion(s))) {
      hits.push_back({{static_cast<float>(s.vmag), k}, s.id});
    }
  }
  std::sort(hits.begin(), hits.end());
  std::vector<std::int64_t> out;
  for (const auto& h : hits) out.push_back(h.second);
  return out;
}

TEST(SkyIndex, ConeMatchesBruteForceOnRandomCones) {
  const Catalog c = random_sky(30000, 11);
  const SkyIndex index(c);
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int nonempty = 0;
  for (int trial = 0; trial < 300; ++trial) {
    // Include cones at the poles and across RA = 0.
    const double ra = trial % 10 == 0 ? 0.0 : 2.0 * std::numbers::pi * u01(rng);
    const double dec = trial % 25 == 0 ? (trial % 50 == 0 ? 90.0 : -90.0) * kDeg : std::asin(2.0 * u01(rng) - 1.0);
    const double radius = (0.1 + 20.0 * u01(rng)) * kDeg;
    const double mag_max = -1.0 + 9.5 * u01(rng);
    const Vec3 centre = unit_vector(ra, dec);
    const auto expected =
        brute_force(c, mag_max, [&](const StarMotion& m) { return m.p0.dot(centre) >= std::cos(radius); });
    ASSERT_EQ(ids(index.cone(centre, radius, mag_max)), expected) << "trial " << trial;
    nonempty += !expected.empty();
  }
  EXPECT_GT(nonempty, 250);
}

TEST(SkyIndex, ApparentConeMatchesBruteForce) {
  const Catalog c = random_sky(30000, 13);
  const SkyIndex index(c);
  const ApparentPlace ap(Epoch::parse_utc("2015-01-01T00:00:00"), Vec3(5000.0, -3000.0, 2000.0));
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 centre = unit_vector(2.0 * std::numbers::pi * u01(rng), std::asin(2.0 * u01(rng) - 1.0));
    const double radius = (1.0 + 10.0 * u01(rng)) * kDeg;
    const auto expected =
        brute_force(c, 7.5, [&](const StarMotion& m) { return ap.apparent(m).dot(centre) >= std::cos(radius); });
    const auto found = index.cone(centre, radius, 7.5, ap);
    ASSERT_EQ(ids(found), expected) << "trial " << trial;
    for (const auto& f : found) EXPECT_LT((f.u_i - ap.apparent(index.motion(f.index))).norm(), 1e-15);
  }
}

TEST(SkyIndex, FieldMatchesBruteForceGnomonicTest) {
  const Catalog c = random_sky(30000, 15);
  const SkyIndex index(c);
  const ApparentPlace ap(Epoch::parse_utc("2015-01-01T00:00:00"));
  std::mt19937_64 rng(16);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 100; ++trial) {
    FieldOfView fov;
    fov.q_i_s = Quat(n01(rng), n01(rng), n01(rng), n01(rng)).normalized();
    fov.fov_x_rad = 12.0 * kDeg;
    fov.fov_y_rad = 9.0 * kDeg;
    const Mat3 C_s_i = fov.q_i_s.toRotationMatrix().transpose();
    const double tx = std::tan(6.0 * kDeg), ty = std::tan(4.5 * kDeg);
    const auto expected = brute_force(c, 7.0, [&](const StarMotion& m) {
      const Vec3 u = C_s_i * ap.apparent(m);
      return u.z() > 0 && std::abs(u.x()) <= tx * u.z() && std::abs(u.y()) <= ty * u.z();
    });
    ASSERT_EQ(ids(index.field(fov, 7.0, ap)), expected) << "trial " << trial;
  }
}

TEST(SkyIndex, WholeSkyAndEmptyQueries) {
  const Catalog c = random_sky(5000, 17);
  const SkyIndex index(c);
  EXPECT_EQ(index.cone(Vec3::UnitX(), std::numbers::pi, 99.0).size(), c.stars.size());
  EXPECT_TRUE(index.cone(Vec3::UnitX(), 1e-6, -5.0).empty());
}

}  // namespace
}  // namespace starfix::catalog
