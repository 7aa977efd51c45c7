// Identification with the field of view known only within +-10 %: frames rendered with the true 12 deg camera,
// solved by a pipeline told 12.84 deg (7 % wide) or 11.28 deg (6 % narrow). Every frame solves, none falsely; the
// fitted field of view is within 0.02 % of the truth and within 4 of its sigma; the attitude error, normalised by
// the covariance that holds the focal length's uncertainty, has the RMS of a consistent estimate. Without the
// tolerance the wrong camera identifies nothing (what the issue measured: 0.3 % off gave no_match).
#include <gtest/gtest.h>

#include "starfix/config/sensor_yaml.hpp"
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

struct Frames {
  SensorConfig truth;
  PipelineResources resources;
  std::vector<render::Pose> poses;
  std::vector<cv::Mat> images;
};

const Frames& frames() {
  static const Frames f = [] {
    Frames fr;
    fr.truth = config::load_sensor_config(test::default_sensor_file());
    fr.resources = load_pipeline_resources(fr.truth, test::built_catalog_file(), "");
    fr.poses = sim::random_poses(24, 31, Epoch::parse_utc("2015-01-01T00:00:00"));
    render::FrameRenderer r(fr.truth, *fr.resources.index,
                            render::make_osmesa_rasterizer(1024, 1024, fr.truth.optics.psf_sigma_px));
    for (std::size_t k = 0; k < fr.poses.size(); ++k) {
      fr.images.push_back(test_support::dn_image(r.render(fr.poses[k], 100 + k)));
    }
    return fr;
  }();
  return f;
}

struct Outcome {
  int solved = 0, wrong = 0;
  double max_fov_error = 0.0, max_fov_z = 0.0, sum_nees = 0.0;
};

Outcome solve_all(double fov_factor, double tolerance) {
  const Frames& f = frames();
  SensorConfig told = f.truth;
  told.camera.fov_x_deg *= fov_factor;
  starid::IdentifyOptions io = identify_options_for(told);
  io.scale_tolerance = tolerance;
  AttitudePipeline pipe(told, f.resources, io);
  const double W = 1024.0;
  Outcome out;
  for (std::size_t k = 0; k < f.images.size(); ++k) {
    const FrameResult r =
        pipe.process(f.images[k], f.poses[k].t, Vec3::Zero(), Vec3::Zero(), SolveMode::kLostInSpace, {}, 0.0);
    if (r.solution.status != starid::SolveStatus::kOk) continue;
    ++out.solved;
    const Vec3 theta = test_support::attitude_error_rad(f.poses[k].q_i_s, r.solution.C_s_i);
    if (theta.norm() > 60.0 * kArcsec) {
      ++out.wrong;
      continue;
    }
    out.sum_nees += theta.dot(r.solution.P.inverse() * theta);
    const double fov = 2.0 * std::atan(0.5 * W / r.solution.focal_px) / kDeg;
    const double sigma = r.solution.focal_sigma_px * W / (std::pow(r.solution.focal_px, 2) + 0.25 * W * W) / kDeg;
    out.max_fov_error = std::max(out.max_fov_error, std::abs(fov / f.truth.camera.fov_x_deg - 1.0));
    if (tolerance > 0.0) out.max_fov_z = std::max(out.max_fov_z, std::abs(fov - f.truth.camera.fov_x_deg) / sigma);
  }
  return out;
}

TEST(UnknownScale, SolvesWithTheFieldOfView7PercentWideOr6PercentNarrow) {
  for (double factor : {1.07, 0.94}) {
    const Outcome o = solve_all(factor, 0.1);
    EXPECT_EQ(o.solved, 24) << factor;
    EXPECT_EQ(o.wrong, 0) << factor;
    EXPECT_LT(o.max_fov_error, 2e-4) << factor;
    EXPECT_LT(o.max_fov_z, 4.0) << factor;
    // NEES per frame 3 for a consistent estimate; over 24 frames its mean is 3 +- 0.7 (2 sigma).
    EXPECT_NEAR(o.sum_nees / std::max(1, o.solved - o.wrong), 3.0, 1.0) << factor;
  }
}

TEST(UnknownScale, ADenseFieldKeepsItsEdgeStars) {
  // A dense field (frame 220 of `render --random 500 --seed 41` when poses were drawn in sequence): 245 detections.
  // Told 6 % narrow, the first focal-length fit from every loosely verified star was pulled off by a chance neighbour
  // at the edge, and the refinement kept 6 central stars (roll 100" off). The scale now comes from the brightest stars
  // and is refitted at every refinement step: the solution keeps as many stars as with the scale known and its error
  // stays within its covariance.
  const Frames& f = frames();
  render::Pose pose;
  pose.t = Epoch::parse_utc("2015-01-01T00:00:00");
  pose.q_i_s = Quat(0.1195652825206717, 0.41798241173070383, -0.88843273116174981, -0.1472485276666976);
  render::FrameRenderer r(f.truth, *f.resources.index,
                          render::make_osmesa_rasterizer(1024, 1024, f.truth.optics.psf_sigma_px));
  const cv::Mat dn = test_support::dn_image(r.render(pose, 41 * 1000003ULL + 220));
  AttitudePipeline known(f.truth, f.resources);
  const FrameResult k = known.process(dn, pose.t, Vec3::Zero(), Vec3::Zero(), SolveMode::kLostInSpace, {}, 0.0);
  ASSERT_EQ(k.solution.status, starid::SolveStatus::kOk);
  ASSERT_GT(k.n_detected, 200);
  SensorConfig told = f.truth;
  told.camera.fov_x_deg *= 0.94;
  told.camera.fov_tolerance = 0.1;
  AttitudePipeline pipe(told, f.resources);
  const FrameResult u = pipe.process(dn, pose.t, Vec3::Zero(), Vec3::Zero(), SolveMode::kLostInSpace, {}, 0.0);
  ASSERT_EQ(u.solution.status, starid::SolveStatus::kOk);
  EXPECT_GE(u.solution.matches.size(), k.solution.matches.size() * 9 / 10);
  const Vec3 theta = test_support::attitude_error_rad(pose.q_i_s, u.solution.C_s_i);
  EXPECT_LT(theta.dot(u.solution.P.inverse() * theta), 16.3);  // chi^2(3 dof) at 1e-3
}

TEST(UnknownScale, TheWrongCameraWithoutToleranceIdentifiesNothing) {
  const Outcome o = solve_all(1.07, 0.0);
  EXPECT_EQ(o.solved - o.wrong, 0);
}

}  // namespace
}  // namespace starfix::pipeline
