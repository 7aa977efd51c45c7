// Renders one star-sensor frame at the attitude given on the command line and solves it lost-in-space, printing
// the attitude error. Usage: render_and_solve SENSOR.yaml CATALOG.fits RA_DEG DEC_DEG ROLL_DEG [PATTERN_DB]
// Exit code 0 when the solution is within 5" of the truth.
#include <cstdlib>
#include <iostream>
#include <string>

#include "starfix/config/sensor_yaml.hpp"
#include "starfix/core/rotation.hpp"
#include "starfix/core/units.hpp"
#include "starfix/pipeline/attitude_pipeline.hpp"
#include "starfix/render/frame_renderer.hpp"
#include "starfix/render/rasterizer.hpp"

int main(int argc, char** argv) {
  using namespace starfix;
  if (argc < 6) {
    std::cerr << "usage: render_and_solve SENSOR.yaml CATALOG.fits RA_DEG DEC_DEG ROLL_DEG [PATTERN_DB]\n";
    return 2;
  }
  try {
    const SensorConfig sensor = config::load_sensor_config(argv[1]);
    const pipeline::PipelineResources resources =
        pipeline::load_pipeline_resources(sensor, argv[2], argc > 6 ? argv[6] : "", &std::cerr);

    // The boresight (sensor +z) at (RA, Dec), rolled about it: C_i_s from a 3-1-3 rotation.
    const double ra = std::atof(argv[3]) * kDeg, dec = std::atof(argv[4]) * kDeg, roll = std::atof(argv[5]) * kDeg;
    const Mat3 C_i_s = (Eigen::AngleAxisd(ra + kDeg * 90.0, Vec3::UnitZ()) *
                        Eigen::AngleAxisd(kDeg * 90.0 - dec, Vec3::UnitX()) * Eigen::AngleAxisd(roll, Vec3::UnitZ()))
                           .toRotationMatrix();
    render::Pose pose;
    pose.t = Epoch::parse_utc("2026-12-15T00:00:00");
    pose.q_i_s = Quat(C_i_s);

    render::FrameRenderer renderer(
        sensor, *resources.index,
        render::make_rasterizer("auto", sensor.camera.width_px, sensor.camera.height_px, sensor.optics.psf_sigma_px)
            .rasterizer);
    const render::RenderedFrame frame = renderer.render(pose, 1);
    cv::Mat dn;
    cv::Mat(frame.image.height, frame.image.width, CV_16U, const_cast<std::uint16_t*>(frame.image.dn.data()))
        .convertTo(dn, CV_32F);

    pipeline::AttitudePipeline solver(sensor, resources);
    const pipeline::FrameResult r =
        solver.process(dn, pose.t, pose.v_i, pose.r_i, pipeline::SolveMode::kLostInSpace, std::nullopt, 0.0);
    std::cout << frame.truth.size() << " stars drawn, " << r.n_detected << " detected, " << r.solution.matches.size()
              << " matched: " << starid::to_string(r.solution.status) << "\n";
    if (r.solution.status != starid::SolveStatus::kOk) return 1;
    const Vec3 e = rotvec_from_dcm(C_i_s.transpose() * r.solution.q_i_s.toRotationMatrix()) / kArcsec;
    std::cout << "attitude error " << e.norm() << " arcsec (cross " << std::hypot(e.x(), e.y()) << ", roll "
              << std::abs(e.z()) << ")\n";
    return e.norm() < 5.0 ? 0 : 1;
  } catch (const std::exception& ex) {
    std::cerr << "render_and_solve: " << ex.what() << "\n";
    return 1;
  }
}
