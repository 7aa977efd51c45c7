// The camera fit on synthetic sky images: 20 images of 60 stars at known directions seen through a distorted,
// decentred 1024 x 768 camera with 0.05 px centroid noise (a bright star's), the attitudes and the camera known only
// roughly. The fit recovers focal length, principal point and k1 within the real-camera issue's tolerances and
// within 3 of its own sigmas; k2 (0.02 moves a corner star by 0.003 px in an 11 deg field) and the absent
// tangential terms are not determined and stay fixed, said so; the chi-square per degree of freedom is the noise's.
// The principal point is seen only through the distortion centre: its sigma is 0.3 px here and grows as
// sigma_centroid / sqrt(stars) (0.74 px with 40 stars of 0.1 px).
#include "starfix/pipeline/camera_fit.hpp"

#include <gtest/gtest.h>

#include <random>

#include "starfix/core/rotation.hpp"
#include "starfix/core/units.hpp"

namespace starfix::pipeline {
namespace {

struct Scene {
  CameraConfig truth, initial;
  std::vector<CalibrationImage> images;
};

Scene scene(std::uint64_t seed, double p1 = 0.0) {
  Scene s;
  s.truth.width_px = 1024;
  s.truth.height_px = 768;
  s.truth.fov_x_deg = 11.4;
  s.truth.cx_px = 530.0;
  s.truth.cy_px = 371.0;
  s.truth.k1 = 0.1;
  s.truth.k2 = -0.02;
  s.truth.p1 = p1;
  s.initial = s.truth;
  s.initial.fov_x_deg = 11.4 * 1.004;  // a data sheet's value
  s.initial.cx_px = s.initial.cy_px = -1.0;
  s.initial.k1 = s.initial.k2 = s.initial.p1 = 0.0;
  const CameraModel cam(s.truth);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(0.0, 1023.0), uy(0.0, 767.0), angle(-3.14, 3.14);
  std::normal_distribution<double> noise(0.0, 0.05), tilt(0.0, 30.0 * kArcsec);
  for (int j = 0; j < 20; ++j) {
    const Mat3 C_s_i = dcm_from_rotvec(Vec3(angle(rng), angle(rng) / 2, angle(rng)));
    CalibrationImage im;
    im.C_s_i = dcm_from_rotvec(-Vec3(tilt(rng), tilt(rng), tilt(rng))) * C_s_i;  // solved with the rough camera
    for (int k = 0; k < 60; ++k) {
      const Pixel p{ux(rng), uy(rng)};
      starid::StarMatch m;
      m.r_i = C_s_i.transpose() * cam.unproject(p);
      m.p = {p.x + noise(rng), p.y + noise(rng)};
      m.cov_px = Eigen::Matrix2d::Identity() * 0.0025;
      im.matches.push_back(m);
    }
    s.images.push_back(im);
  }
  return s;
}

TEST(CameraFit, RecoversFocalLengthPrincipalPointAndDistortion) {
  const Scene s = scene(11);
  const CameraFit fit = fit_camera(s.initial, s.images);
  const double f_true = CameraModel(s.truth).focal_px();
  EXPECT_LT(std::abs(fit.value[kFocal] / f_true - 1.0), 1e-4);  // 0.01 %
  EXPECT_LT(std::abs(fit.value[kCx] - 530.0), 0.5);
  EXPECT_LT(std::abs(fit.value[kCy] - 371.0), 0.5);
  EXPECT_LT(std::abs(fit.value[kK1] - 0.1), 0.005);
  const double truth[kCameraParameters] = {f_true, 530.0, 371.0, 0.1, -0.02, 0.0, 0.0};
  EXPECT_LT(fit.sigma[kCx], 0.5);
  EXPECT_LT(fit.sigma[kCy], 0.5);
  EXPECT_TRUE(fit.fixed[kK2]);
  EXPECT_NE(fit.why_fixed[kK2].find("not determined"), std::string::npos) << fit.why_fixed[kK2];
  for (int p : {kFocal, kCx, kCy, kK1}) {
    ASSERT_FALSE(fit.fixed[p]) << camera_parameter_name(p) << ": " << fit.why_fixed[p];
    EXPECT_GT(fit.sigma[p], 0.0);
    EXPECT_LT(std::abs(fit.value[p] - truth[p]), 3.0 * fit.sigma[p]) << camera_parameter_name(p);
  }
  // No tangential distortion in the truth: p1, p2 are not significant and stay at 0.
  EXPECT_TRUE(fit.fixed[kP1]);
  EXPECT_TRUE(fit.fixed[kP2]);
  EXPECT_EQ(fit.value[kP1], 0.0);
  EXPECT_NEAR(fit.chi2_per_dof, 1.0, 0.15);
  EXPECT_NEAR(fit.rms_px, 0.05, 0.008);
  EXPECT_EQ(fit.stars, 1200);
  EXPECT_NEAR(CameraModel(fit.camera).focal_px(), fit.value[kFocal], 1e-6);
}

TEST(CameraFit, KeepsTangentialDistortionTheDataSupport) {
  const Scene s = scene(12, 2e-3);
  const CameraFit fit = fit_camera(s.initial, s.images);
  ASSERT_FALSE(fit.fixed[kP1]) << fit.why_fixed[kP1];
  EXPECT_LT(std::abs(fit.value[kP1] - 2e-3), 3.0 * fit.sigma[kP1]);
}

TEST(CameraFit, SigmasAreHonestOverSeeds) {
  // The normalised focal-length error over 12 seeds: RMS near 1 (0.6-1.5 for 12 draws).
  double sum2 = 0.0;
  const int n = 12;
  for (int seed = 100; seed < 100 + n; ++seed) {
    const Scene s = scene(static_cast<std::uint64_t>(seed));
    const CameraFit fit = fit_camera(s.initial, s.images);
    const double z = (fit.value[kFocal] - CameraModel(s.truth).focal_px()) / fit.sigma[kFocal];
    sum2 += z * z;
  }
  const double rms = std::sqrt(sum2 / n);
  EXPECT_GT(rms, 0.6);
  EXPECT_LT(rms, 1.5);
}

TEST(CameraFit, DropsAFalseMatch) {
  Scene s = scene(14);
  s.images[3].matches[5].p.x += 3.0;  // a blend or a false match: 60 sigma off
  const CameraFit fit = fit_camera(s.initial, s.images);
  EXPECT_GE(fit.outliers, 1);
  EXPECT_LE(fit.outliers, 2);
  EXPECT_LT(std::abs(fit.value[kFocal] / CameraModel(s.truth).focal_px() - 1.0), 1e-4);
  EXPECT_NEAR(fit.chi2_per_dof, 1.0, 0.15);
}

TEST(CameraFit, TooFewImagesIsAnError) {
  const Scene s = scene(13);
  EXPECT_THROW(fit_camera(s.initial, {s.images.front()}), std::invalid_argument);
}

}  // namespace
}  // namespace starfix::pipeline
