// Frames of a "real camera" (1024 x 768, 11.4 deg, pincushion lens k1 0.1 / k2 -0.02 with a decentred principal
// point, cos^6 vignetting, a sky of 300 e-/px with a 300 e- gradient, 0.1 % hot pixels) solved two ways:
// - by a full sensor file told the field of view 7 % wide, with a 10 % tolerance;
// - by a geometry-only sensor file (the camera section alone: no photometry, gain, saturation or PSF width) told
//   it 6 % narrow. The pipeline then measures the gain from the stars' pixel residuals, reads saturation from the
//   image and sets the verification depth from the detection count.
// Either way every frame solves, none falsely, the fitted field of view is within 0.02 % of the truth, and the
// attitude error normalised by the reported covariance has the NEES of a consistent estimate.
#include <gtest/gtest.h>

#include "starfix/core/units.hpp"
#include "starfix/pipeline/attitude_pipeline.hpp"
#include "starfix/pipeline/sensor_options.hpp"
#include "starfix/render/frame_renderer.hpp"
#include "starfix/render/rasterizer.hpp"
#include "starfix/sim/poses.hpp"
#include "support/default_files.hpp"
#include "support/frame_images.hpp"

namespace starfix::pipeline {
namespace {

constexpr int kW = 1024, kH = 768, kFrames = 24;

SensorConfig real_camera() {
  SensorConfig s;
  s.camera.width_px = kW;
  s.camera.height_px = kH;
  s.camera.fov_x_deg = 11.4;
  s.camera.cx_px = 530.0;
  s.camera.cy_px = 372.0;
  s.camera.k1 = 0.1;
  s.camera.k2 = -0.02;
  s.optics.psf_sigma_px = 0.9;
  s.optics.vignetting_exponent = 6.0;
  s.detector.hot_pixel_fraction = 1e-3;
  s.sensor_seed = 7;
  return s;
}

struct Frames {
  PipelineResources resources;
  std::vector<render::Pose> poses;
  std::vector<cv::Mat> images;
};

const Frames& frames() {
  static const Frames f = [] {
    Frames fr;
    const SensorConfig truth = real_camera();
    fr.resources = load_pipeline_resources(truth, test::built_catalog_file(), "");
    fr.poses = sim::random_poses(kFrames, 41, Epoch::parse_utc("2015-01-01T00:00:00"));
    render::FrameRenderer r(truth, *fr.resources.index, render::make_cpu_rasterizer(kW, kH, truth.optics.psf_sigma_px));
    render::RenderOptions ro;
    ro.sky_background_e = 300.0;
    ro.sky_gradient_e = 300.0;
    for (std::size_t k = 0; k < fr.poses.size(); ++k) {
      fr.images.push_back(test_support::dn_image(r.render(fr.poses[k], 500 + k, ro)));
    }
    return fr;
  }();
  return f;
}

struct Outcome {
  int solved = 0, wrong = 0;
  double max_fov_error = 0.0, sum_nees = 0.0;
  std::vector<double> gains;  // the gain each frame's extraction estimated, DN/e-
  double median_gain() const {
    std::vector<double> g = gains;
    std::nth_element(g.begin(), g.begin() + static_cast<std::ptrdiff_t>(g.size() / 2), g.end());
    return g.empty() ? 0.0 : g[g.size() / 2];
  }
};

Outcome solve_all(const SensorConfig& told) {
  const Frames& f = frames();
  AttitudePipeline pipe(told, f.resources);
  Outcome out;
  for (std::size_t k = 0; k < f.images.size(); ++k) {
    const FrameResult r =
        pipe.process(f.images[k], f.poses[k].t, Vec3::Zero(), Vec3::Zero(), SolveMode::kLostInSpace, {}, 0.0);
    out.gains.push_back(pipe.last_extraction().gain_dn_per_e);
    if (r.solution.status != starid::SolveStatus::kOk) continue;
    ++out.solved;
    const Vec3 theta = test_support::attitude_error_rad(f.poses[k].q_i_s, r.solution.C_s_i);
    if (theta.norm() > 60.0 * kArcsec) {
      ++out.wrong;
      continue;
    }
    out.sum_nees += theta.dot(r.solution.P.inverse() * theta);
    const double fov = 2.0 * std::atan(0.5 * kW / r.solution.focal_px) / kDeg;
    out.max_fov_error = std::max(out.max_fov_error, std::abs(fov / 11.4 - 1.0));
  }
  return out;
}

TEST(RealCamera, FullSensorFileWithTheFieldOfView7PercentWide) {
  SensorConfig told = real_camera();
  told.camera.fov_x_deg *= 1.07;
  told.camera.fov_tolerance = 0.1;
  const Outcome o = solve_all(told);
  EXPECT_EQ(o.solved, kFrames);
  EXPECT_EQ(o.wrong, 0);
  EXPECT_LT(o.max_fov_error, 2e-4);
  // NEES per frame 3 for a consistent estimate; over 24 frames its mean is 3 +- 0.7 (2 sigma).
  EXPECT_NEAR(o.sum_nees / std::max(1, o.solved - o.wrong), 3.0, 1.0);
}

TEST(RealCamera, GeometryOnlySensorWithTheFieldOfView6PercentNarrow) {
  SensorConfig told;  // the placeholders of a geometry-only file, not the truth's photometry
  told.geometry_only = true;
  told.camera = real_camera().camera;
  told.camera.fov_x_deg *= 0.94;
  told.camera.fov_tolerance = 0.1;
  told.optics.psf_sigma_px = 0.8;
  const Outcome o = solve_all(told);
  EXPECT_EQ(o.solved, kFrames);
  EXPECT_EQ(o.wrong, 0);
  EXPECT_LT(o.max_fov_error, 2e-4);
  // The covariance is scaled up by the fit's chi-square where that exceeds 1: conservative, never overconfident.
  EXPECT_NEAR(o.sum_nees / std::max(1, o.solved - o.wrong), 3.0, 1.2);
  // The true gain is 0.30 DN/e-. The file has no PRNU, so the truth's 1 % adds variance in proportion to the signal's
  // square, read as gain: g (1 + 0.01^2 S) for a pixel of S e-, ~1.5 g where the pooled stars' brightest pixels
  // (~5000 e-) weigh most. Over these 24 fields the estimates run 0.42-0.55 (median 0.45); a field of fainter
  // stars reads lower (an earlier draw of these attitudes gave 0.37), so the bound is that of the model, not a draw.
  EXPECT_GT(o.median_gain(), 0.25);
  EXPECT_LT(o.median_gain(), 0.30 * (1.0 + 0.01 * 0.01 * 7000.0));
}

TEST(RealCamera, TrackingStartsFromTheFittedFocalLengthAndFitsItAgain) {
  // Told 7 % wide: tracking with the nominal focal length would miss every star beyond ~70 px from the centre.
  SensorConfig told = real_camera();
  told.camera.fov_x_deg *= 1.07;
  told.camera.fov_tolerance = 0.1;
  const Frames& f = frames();
  AttitudePipeline pipe(told, f.resources);
  const FrameResult lis =
      pipe.process(f.images[0], f.poses[0].t, Vec3::Zero(), Vec3::Zero(), SolveMode::kLostInSpace, {}, 0.0);
  ASSERT_EQ(lis.solution.status, starid::SolveStatus::kOk);
  // The next frame of a slow sequence: the same sky, the prior 0.1 deg off.
  const Quat prior = lis.solution.q_i_s * Quat(Eigen::AngleAxisd(0.1 * kDeg, Vec3::UnitX()));
  const FrameResult tr = pipe.process(f.images[0], f.poses[0].t, Vec3::Zero(), Vec3::Zero(), SolveMode::kTrack, prior,
                                      0.2 * kDeg, lis.solution.focal_px);
  ASSERT_EQ(tr.solution.status, starid::SolveStatus::kOk);
  EXPECT_EQ(tr.solution.mode, "track");
  EXPECT_GT(tr.solution.focal_sigma_px, 0.0);
  const double fov = 2.0 * std::atan(0.5 * kW / tr.solution.focal_px) / kDeg;
  EXPECT_LT(std::abs(fov / 11.4 - 1.0), 2e-4);
  const Vec3 theta = test_support::attitude_error_rad(f.poses[0].q_i_s, tr.solution.C_s_i);
  EXPECT_LT(theta.head<2>().norm(), 5.0 * std::sqrt(tr.solution.P(0, 0) + tr.solution.P(1, 1)));
  // Without the fitted focal length (the nominal, 7 % off) the same tracking fails.
  const FrameResult nominal =
      pipe.process(f.images[0], f.poses[0].t, Vec3::Zero(), Vec3::Zero(), SolveMode::kTrack, prior, 0.2 * kDeg);
  EXPECT_NE(nominal.solution.status, starid::SolveStatus::kOk);
}

TEST(RealCamera, VerificationDepthFollowsTheDetectionCount) {
  // 1000 stars spread evenly over magnitudes 0-10 on the whole sky. A field of 1/50 of the sky with 9 detections
  // asks for 2 x 9 x 50 = 900 stars: the 900th brightest has magnitude 8.99.
  std::vector<double> vmag;
  for (int k = 0; k < 1000; ++k) vmag.push_back(k / 100.0);
  const double sky = 4.0 * M_PI;
  EXPECT_DOUBLE_EQ(verify_mag_for_detections(vmag, sky / 50.0, 9), 8.99);
  // 8 detections is the floor: 2 x 8 x 10 = 160 stars for 1/10 of the sky, magnitude 1.59.
  EXPECT_DOUBLE_EQ(verify_mag_for_detections(vmag, sky / 10.0, 3), 1.59);
  // Deeper than the catalogue: its faintest star.
  EXPECT_DOUBLE_EQ(verify_mag_for_detections(vmag, sky / 100.0, 20), 9.99);
}

}  // namespace
}  // namespace starfix::pipeline
