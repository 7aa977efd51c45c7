#include "starfix/core/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace starfix {
namespace {

TEST(Camera, DefaultGeometryIsTheDesignPoint) {
  const CameraModel cam(CameraConfig{});
  // 512 / tan(6 deg) = 4871.35 (the "4871.6" of the design notes is rounded).
  EXPECT_NEAR(cam.focal_px(), 512.0 / 0.10510423526567647, 1e-9);
  EXPECT_NEAR(cam.focal_px(), 4871.6, 0.3);
  EXPECT_DOUBLE_EQ(cam.cx(), 511.5);  // centre of a 1024-pixel row in the centre-of-pixel convention
  EXPECT_DOUBLE_EQ(cam.cy(), 511.5);
  EXPECT_NEAR(cam.fov_x_rad() * 180.0 / std::numbers::pi, 12.0, 1e-12);
  // The boresight lands on the principal point; +x of the sensor frame is along columns.
  const auto p = cam.project(Vec3::UnitZ());
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ(p->x, 511.5);
  const auto q = cam.project(Vec3(std::tan(1e-3), 0, 1));
  EXPECT_NEAR(q->x - 511.5, cam.focal_px() * std::tan(1e-3), 1e-9);
  EXPECT_DOUBLE_EQ(q->y, 511.5);
  // The field edge (6 deg off-axis along x) is the outer edge of the last pixel.
  EXPECT_NEAR(cam.project(Vec3(std::tan(6.0 * std::numbers::pi / 180), 0, 1))->x, 1023.5, 1e-9);
  EXPECT_FALSE(cam.project(Vec3(0, 0, -1)));
}

class CameraRoundTrip : public ::testing::TestWithParam<CameraConfig> {};

TEST_P(CameraRoundTrip, PixelToDirectionToPixelIsExact) {
  const CameraModel cam(GetParam());
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> ux(-0.5, cam.width() - 0.5), uy(-0.5, cam.height() - 0.5);
  double worst = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const Pixel p{ux(rng), uy(rng)};
    const Vec3 u = cam.unproject(p);
    EXPECT_NEAR(u.norm(), 1.0, 1e-15);
    const auto back = cam.project(u);
    ASSERT_TRUE(back);
    worst = std::max(worst, std::hypot(back->x - p.x, back->y - p.y));
  }
  EXPECT_LT(worst, 1e-9);
}

CameraConfig distorted() {
  CameraConfig c;
  c.k1 = -0.05;
  c.k2 = 0.01;
  c.p1 = 2e-4;
  c.p2 = -1e-4;
  c.cx_px = 515.25;
  c.cy_px = 508.75;
  return c;
}

INSTANTIATE_TEST_SUITE_P(Cameras, CameraRoundTrip, ::testing::Values(CameraConfig{}, distorted()));

TEST(Camera, DistortionMovesOffAxisPointsOnly) {
  const CameraModel ideal(CameraConfig{}), lens(distorted());
  const Vec3 off(0.08, -0.06, 1.0);
  // Offsets from each camera's own principal point: k1 = -0.05 pulls a point at r = 0.1 inwards by ~0.05%.
  const double dx = (lens.project(off)->x - lens.cx()) - (ideal.project(off)->x - ideal.cx());
  const double dy = (lens.project(off)->y - lens.cy()) - (ideal.project(off)->y - ideal.cy());
  const double r2 = 0.08 * 0.08 + 0.06 * 0.06;
  const double radial = -0.05 * r2 + 0.01 * r2 * r2;
  const double expected_dx =
      ideal.focal_px() * (0.08 * radial + 2 * 2e-4 * 0.08 * -0.06 + -1e-4 * (r2 + 2 * 0.08 * 0.08));
  EXPECT_NEAR(dx, expected_dx, 1e-9);
  EXPECT_LT(dx, -0.1);
  EXPECT_GT(dy, 0.1);
  // On the optical axis the distortion is zero: only the principal point shifts it.
  EXPECT_NEAR(lens.project(Vec3::UnitZ())->x, 515.25, 1e-12);
}

}  // namespace
}  // namespace starfix
