#include "starfix/sim/poses.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "starfix/core/camera.hpp"
#include "starfix/core/earth.hpp"

namespace starfix::sim {
namespace {

const std::string kData = std::string(STARFIX_SOURCE_DIR) + "/tests/apps/data/";

TEST(PoseCsv, BadRowsComeBackWithLineNumbersAndReasons) {
  const auto rows = read_pose_csv(kData + "poses_with_bad_rows.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_TRUE(rows[0].pose);
  EXPECT_EQ(rows[0].line, 2u);
  EXPECT_DOUBLE_EQ(rows[0].pose->r_i.x(), 7.0e6);
  EXPECT_DOUBLE_EQ(rows[0].pose->v_i.y(), 7500.0);
  EXPECT_FALSE(rows[1].pose);
  EXPECT_EQ(rows[1].line, 3u);
  EXPECT_NE(rows[1].error.find("column 'qw'"), std::string::npos) << rows[1].error;
  EXPECT_FALSE(rows[2].pose);
  EXPECT_NE(rows[2].error.find("norm 0.9"), std::string::npos) << rows[2].error;
  EXPECT_FALSE(rows[3].pose);
  EXPECT_NE(rows[3].error.find("time_utc"), std::string::npos) << rows[3].error;
  ASSERT_TRUE(rows[4].pose);
  // Scalar first in the file: (0, 1, 0, 0) is a half turn about x.
  EXPECT_NEAR(rows[4].pose->q_i_s.x(), 1.0, 1e-15);
  EXPECT_NEAR(rows[4].pose->t.seconds_since(rows[0].pose->t), 4.0, 1e-6);
}

TEST(PoseCsv, UnreadableFileOrMissingColumnIsAnError) {
  try {
    read_pose_csv(kData + "poses_missing_column.csv");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("lacks column 'qz'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_pose_csv("/nonexistent/poses.csv"), std::runtime_error);
}

TEST(RandomPoses, UniformOverTheRotationGroup) {
  const auto poses = random_poses(20000, 3, Epoch());
  // For a uniform rotation, the boresight is uniform on the sphere (mean 0, E[z^2] = 1/3) and E[q_w^2] = 1/4.
  Vec3 mean = Vec3::Zero();
  double zz = 0, ww = 0;
  for (const auto& p : poses) {
    ASSERT_NEAR(p.q_i_s.norm(), 1.0, 1e-12);
    const Vec3 b = p.q_i_s * Vec3::UnitZ();
    mean += b;
    zz += b.z() * b.z();
    ww += p.q_i_s.w() * p.q_i_s.w();
  }
  const double n = static_cast<double>(poses.size());
  EXPECT_LT((mean / n).norm(), 4.0 * std::sqrt(1.0 / (3.0 * n)) * std::sqrt(3.0));
  EXPECT_NEAR(zz / n, 1.0 / 3.0, 4.0 * std::sqrt(4.0 / 45.0 / n));
  EXPECT_NEAR(ww / n, 0.25, 0.01);
  // Reproducible from the seed, and each pose from (seed, frame) alone: frame 9,999,999 of a batch without the rest.
  EXPECT_EQ(random_poses(5, 3, Epoch())[4].q_i_s.coeffs(), poses[4].q_i_s.coeffs());
  EXPECT_EQ(random_pose(3, 4, Epoch()).q_i_s.coeffs(), poses[4].q_i_s.coeffs());
  EXPECT_NEAR(random_pose(3, 9'999'999, Epoch()).q_i_s.norm(), 1.0, 1e-12);
  // Neighbouring frames and seeds are unrelated draws: the boresights of frame k under seeds 3 and 4 agree no more
  // than random directions do (mean dot product ~ 0 within 4 sigma of 1/sqrt(3n)).
  double dot = 0;
  const int n_pairs = 3000;
  for (int k = 0; k < n_pairs; ++k) {
    const Vec3 a = random_pose(3, static_cast<std::size_t>(k), Epoch()).q_i_s * Vec3::UnitZ();
    const Vec3 b = random_pose(4, static_cast<std::size_t>(k), Epoch()).q_i_s * Vec3::UnitZ();
    dot += a.dot(b);
  }
  EXPECT_LT(std::abs(dot / n_pairs), 4.0 / std::sqrt(3.0 * n_pairs));
}

TEST(LimbPoses, EachFrameFromItsIndexAlone) {
  CameraConfig cam;
  const CameraModel camera(cam);
  const Epoch t = Epoch::parse_utc("2015-01-01T00:00:00");
  const auto poses = limb_poses(4, 7, t, 1000e3, 35e3, 0.0, camera);
  const render::Pose p = limb_pose(7, 3, t, 1000e3, 35e3, 0.0, camera);
  EXPECT_EQ(p.q_i_s.coeffs(), poses[3].q_i_s.coeffs());
  EXPECT_EQ(p.r_i, poses[3].r_i);
  // On the sphere at the altitude, at circular-orbit speed, the velocity horizontal.
  EXPECT_NEAR(p.r_i.norm(), wgs84::kA + 1000e3, 1e-6);
  EXPECT_NEAR(p.v_i.norm(), std::sqrt(kMuEarth / p.r_i.norm()), 1e-9);
  EXPECT_NEAR(p.v_i.dot(p.r_i), 0.0, 1e-6 * p.v_i.norm() * p.r_i.norm());
}

}  // namespace
}  // namespace starfix::sim
