#include "starfix/sim/poses.hpp"

#include <gtest/gtest.h>

#include <cmath>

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
  // Reproducible from the seed.
  EXPECT_EQ(random_poses(5, 3, Epoch())[4].q_i_s.coeffs(), poses[4].q_i_s.coeffs());
}

}  // namespace
}  // namespace starfix::sim
