#include "starfix/starid/identify.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "starfix/catalog/io.hpp"
#include "starfix/core/units.hpp"
#include "support/built_catalog.hpp"

namespace starfix::starid {
namespace {

class Identification : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    catalog_ = &test_support::built_catalog();
    index_ = &test_support::built_sky_index();
    const auto t0 = std::chrono::steady_clock::now();
    db_ = new PatternDatabase(PatternDatabase::build(*catalog_, PatternDbOptions{}));
    build_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  static void TearDownTestSuite() { delete db_; }

  // What a detector would report for an attitude: catalogue stars V <= 6.8 at their apparent places projected
  // into the image, brightest first, with centroid noise, optional false stars and dropped stars.
  std::vector<MeasuredStar> synthetic(const Mat3& C_s_i, const catalog::ApparentPlace& ap, std::mt19937_64& rng,
                                      double noise_px, int false_stars, double drop_fraction) const {
    std::normal_distribution<double> g(0.0, 1.0);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    catalog::FieldOfView fov{quat_from_dcm(C_s_i.transpose()), cam_.fov_x_rad(), cam_.fov_y_rad(), 0.0};
    std::vector<std::pair<double, MeasuredStar>> list;
    for (const auto& f : index_->field(fov, 6.8, ap)) {
      if (u01(rng) < drop_fraction) continue;
      const auto p = cam_.project(C_s_i * f.u_i);
      if (!p || !cam_.inside(*p, -3.0)) continue;
      MeasuredStar s;
      s.x = p->x + (noise_px > 0 ? noise_px * g(rng) : 0.0);
      s.y = p->y + (noise_px > 0 ? noise_px * g(rng) : 0.0);
      s.cov = Eigen::Matrix2d::Identity() * std::max(noise_px, 0.01) * std::max(noise_px, 0.01);
      list.push_back({f.vmag, s});
    }
    for (int k = 0; k < false_stars; ++k) {
      MeasuredStar s;
      s.x = u01(rng) * 1023;
      s.y = u01(rng) * 1023;
      s.cov = Eigen::Matrix2d::Identity() * 0.0025;
      list.push_back({3.0 + 4.0 * u01(rng), s});  // false stars as bright as the real ones
    }
    std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<MeasuredStar> out;
    for (auto& e : list) out.push_back(e.second);
    return out;
  }
  static Mat3 random_attitude(std::mt19937_64& rng) {
    std::normal_distribution<double> n;
    return Quat(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
  }
  static double error_rad(const Mat3& a, const Mat3& b) { return rotvec_from_dcm(a * b.transpose()).norm(); }

  CameraModel cam_{CameraConfig{}};
  catalog::ApparentPlace ap_{Epoch::parse_utc("2015-01-01T00:00:00")};
  static const catalog::Catalog* catalog_;
  static const catalog::SkyIndex* index_;
  static PatternDatabase* db_;
  static double build_s_;
};
const catalog::Catalog* Identification::catalog_ = nullptr;
const catalog::SkyIndex* Identification::index_ = nullptr;
PatternDatabase* Identification::db_ = nullptr;
double Identification::build_s_ = 0.0;

TEST_F(Identification, DatabaseBuildsFastAndRoundTrips) {
  EXPECT_LT(build_s_, 60.0);
  EXPECT_GT(db_->size(), 100000u);
  RecordProperty("patterns", std::to_string(db_->size()));
  RecordProperty("build_s", std::to_string(build_s_));
  const std::string path = (std::filesystem::temp_directory_path() / "starfix_patterns_test.db").string();
  db_->save(path);
  const PatternDatabase back = PatternDatabase::load(path);
  EXPECT_EQ(back.size(), db_->size());
  EXPECT_TRUE(back.built_from(*catalog_, PatternDbOptions{}));
  PatternDbOptions other;
  other.mag_max = 6.0;
  EXPECT_FALSE(back.built_from(*catalog_, other));
  // The same shape finds the same patterns in both.
  const auto& p = db_->pattern(12345);
  PatternShape shape;
  shape.largest_rad = p.largest_rad;
  for (int k = 0; k < 5; ++k) shape.ratios[k] = p.ratios[k];
  const auto a = db_->lookup(shape, 0.002, 1e-4), b = back.lookup(shape, 0.002, 1e-4);
  EXPECT_EQ(a, b);
  EXPECT_NE(std::find(a.begin(), a.end(), 12345), a.end());
  // A truncated file is refused with its name.
  std::filesystem::resize_file(path, 1000);
  try {
    PatternDatabase::load(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

TEST_F(Identification, LostInSpaceOnExactPerturbedMissingAndFalseStars) {
  const StarIdentifier id(*index_, *db_, cam_);
  std::mt19937_64 rng(81);
  struct Case {
    double noise_px;
    int false_stars;
    double drop;
  };
  for (const Case c : {Case{0.0, 0, 0.0}, Case{0.1, 0, 0.0}, Case{0.1, 0, 0.3}, Case{0.1, 10, 0.0}}) {
    int ok = 0;
    for (int trial = 0; trial < 60; ++trial) {
      const Mat3 C = random_attitude(rng);
      const Solution s = id.lost_in_space(synthetic(C, ap_, rng, c.noise_px, c.false_stars, c.drop), ap_);
      if (s.status != SolveStatus::kOk) continue;
      ++ok;
      // 0.1 px over ~30 stars: ~0.3" across the boresight, ~12" in roll.
      const Vec3 theta = rotvec_from_dcm(C * s.C_s_i.transpose());
      ASSERT_LT(std::hypot(theta.x(), theta.y()), 3.0 * kArcsec)
          << "noise " << c.noise_px << " false " << c.false_stars;
      ASSERT_LT(std::abs(theta.z()), 80.0 * kArcsec);
    }
    EXPECT_GE(ok, 58) << "noise " << c.noise_px << " false " << c.false_stars << " drop " << c.drop;
  }
}

TEST_F(Identification, RandomDotsAreNeverIdentified) {
  const StarIdentifier id(*index_, *db_, cam_);
  std::mt19937_64 rng(82);
  std::uniform_real_distribution<double> u(0.0, 1023.0);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<MeasuredStar> dots(30);
    for (auto& d : dots) d.x = u(rng), d.y = u(rng), d.cov = Eigen::Matrix2d::Identity() * 0.0025;
    EXPECT_EQ(id.lost_in_space(dots, ap_).status, SolveStatus::kNoMatch);
  }
  std::vector<MeasuredStar> three(3);
  EXPECT_EQ(id.lost_in_space(three, ap_).status, SolveStatus::kTooFewStars);
  EXPECT_EQ(id.lost_in_space({}, ap_).status, SolveStatus::kTooFewStars);
}

TEST_F(Identification, TrackingFollowsASlew) {
  const StarIdentifier id(*index_, *db_, cam_);
  std::mt19937_64 rng(83);
  Mat3 C = random_attitude(rng);
  Solution prev = id.lost_in_space(synthetic(C, ap_, rng, 0.05, 0, 0.0), ap_);
  ASSERT_EQ(prev.status, SolveStatus::kOk);
  const Vec3 rate_per_frame = Vec3(0.2, -0.1, 0.5) * M_PI / 180.0;  // deg per frame, sensor axes
  for (int k = 0; k < 30; ++k) {
    C = dcm_from_rotvec(-rate_per_frame) * C;
    const Solution s = id.track(synthetic(C, ap_, rng, 0.05, 2, 0.1), ap_, prev.q_i_s, 0.5 * M_PI / 180.0);
    ASSERT_EQ(s.status, SolveStatus::kOk) << "frame " << k;
    EXPECT_EQ(s.mode, "track");
    EXPECT_LT(error_rad(s.C_s_i, C), 60.0 * kArcsec);
    prev = s;
  }
  // A prior far off (30 deg) does not give a false track.
  const Mat3 far = dcm_from_rotvec(Vec3(0.5, 0.0, 0.0)) * C;
  EXPECT_NE(id.track(synthetic(C, ap_, rng, 0.05, 0, 0.0), ap_, quat_from_dcm(far.transpose()), 1e-3).status,
            SolveStatus::kOk);
}

}  // namespace
}  // namespace starfix::starid
