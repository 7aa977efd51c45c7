// `starfix calibrate-camera`: focal length, principal point and distortion from sky images (pipeline/camera_fit).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "starfix/apps/commands.hpp"
#include "starfix/apps/io_util.hpp"
#include "starfix/apps/paths.hpp"
#include "starfix/apps/study_cli.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/core/units.hpp"
#include "starfix/pipeline/camera_fit.hpp"
#include "starfix/pipeline/image_list.hpp"
#include "starfix/pipeline/sensor_options.hpp"
#include "starfix/pipeline/sequence.hpp"

namespace starfix::apps {
namespace {

struct CalibrateCameraOptions {
  std::vector<std::string> inputs, sets;
  std::string out, sensor, catalog, pattern_db, epoch;
  bool no_tangential = false;
  double fov_tolerance = -1.0;  // < 0: the sensor file's camera.fov_tolerance
};

// Identification with a floor under the centroid covariance: the camera model of the first pass is off by up to a
// pixel at the edges (unmodelled distortion), and the chi-square pruning would drop exactly the stars that show it,
// biasing k1 low (by 4 % on rendered frames). The fit uses the centroids' own covariances and removes outliers.
constexpr double kIdentificationFloorPx = 0.5;

// Solves every image lost-in-space with the camera of `sensor`; the solved ones with their matches.
std::vector<pipeline::CalibrationImage> solve_images(const SensorConfig& sensor,
                                                     const pipeline::PipelineResources& resources,
                                                     const std::vector<std::string>& images,
                                                     const std::optional<Epoch>& epoch, const std::string& pass,
                                                     double fov_tolerance, std::vector<double>* focal_px) {
  starid::IdentifyOptions io = pipeline::identify_options_for(sensor);
  io.scale_tolerance = fov_tolerance;
  pipeline::AttitudePipeline pipe(sensor, resources, io);
  pipe.set_identification_floor_px(kIdentificationFloorPx);
  pipeline::SequenceSolver sequence(pipe, pipeline::SolveMode::kLostInSpace, 0.0, epoch);
  std::vector<pipeline::CalibrationImage> out;
  Progress progress("calibrate-camera " + pass, images.size());
  for (std::size_t k = 0; k < images.size(); ++k) {
    const pipeline::SequenceFrame f = sequence.solve_file(images[k]);
    progress.step(k + 1);
    if (!f.error.empty()) {
      std::cerr << "\ncalibrate-camera: " << f.error << "\n";
      continue;
    }
    if (f.result.solution.status != starid::SolveStatus::kOk) continue;
    if (focal_px) focal_px->push_back(f.result.solution.focal_px);
    pipeline::CalibrationImage im{f.result.solution.C_s_i, f.result.solution.matches};
    for (auto& m : im.matches) m.cov_px -= Eigen::Matrix2d::Identity() * std::pow(kIdentificationFloorPx, 2);
    out.push_back(std::move(im));
  }
  progress.finish(std::to_string(out.size()) + " of " + std::to_string(images.size()) + " images solved");
  return out;
}

std::string fit_comments(const pipeline::CameraFit& fit) {
  std::ostringstream os;
  os << "# Camera calibrated by starfix calibrate-camera from " << fit.images << " images, " << fit.stars
     << " matched stars; residual RMS " << std::setprecision(3) << fit.rms_px << " px, chi2/dof " << fit.chi2_per_dof
     << ".\n";
  os << "#   fov_x_deg " << std::setprecision(8) << fit.camera.fov_x_deg << " +- " << std::setprecision(2)
     << fit.fov_x_sigma_deg << "\n";
  for (int p = 0; p < pipeline::kCameraParameters; ++p) {
    os << "#   " << pipeline::camera_parameter_name(p) << " " << std::setprecision(8) << fit.value[p];
    if (fit.fixed[p])
      os << " fixed: " << fit.why_fixed[p] << "\n";
    else
      os << " +- " << std::setprecision(2) << fit.sigma[p] << "\n";
  }
  return os.str();
}

int run_calibrate_camera(const CalibrateCameraOptions& o) {
  SensorConfig sensor = load_command_sensor(o.sensor, o.sets);
  const double fov_tolerance = o.fov_tolerance >= 0.0 ? o.fov_tolerance : sensor.camera.fov_tolerance;
  const std::vector<std::string> images = pipeline::expand_image_list(o.inputs);
  std::optional<Epoch> epoch;
  if (!o.epoch.empty()) epoch = Epoch::parse_utc(o.epoch);
  const pipeline::PipelineResources resources =
      pipeline::load_pipeline_resources(sensor, resolve_catalog(o.catalog), o.pattern_db, &std::cerr);
  pipeline::CameraFitOptions fo;
  fo.tangential = !o.no_tangential;
  // Three passes: the images solved with the given camera, then again with the fitted one (the distortion modelled,
  // the stars near the edges match too).
  pipeline::CameraFit fit;
  for (const char* pass : {"pass 1", "pass 2", "pass 3"}) {
    // The first pass may take the field of view as known only roughly: the images' fitted focal lengths (their
    // median) then start the camera fit.
    const bool first = std::string(pass) == "pass 1";
    std::vector<double> focal;
    const auto solved =
        solve_images(sensor, resources, images, epoch, pass, first ? fov_tolerance : 0.0, first ? &focal : nullptr);
    if (first && fov_tolerance > 0.0 && !focal.empty()) {
      std::nth_element(focal.begin(), focal.begin() + static_cast<long>(focal.size() / 2), focal.end());
      sensor.camera.fov_x_deg = 2.0 * std::atan(0.5 * sensor.camera.width_px / focal[focal.size() / 2]) / kDeg;
    }
    fit = pipeline::fit_camera(sensor.camera, solved, fo);
    sensor.camera = fit.camera;
  }
  sensor.camera.fov_tolerance = 0.0;  // the field of view is now measured
  write_text_atomic(o.out, fit_comments(fit) + config::to_yaml(sensor));
  std::cout << std::fixed << std::setprecision(4) << "calibrate-camera: " << fit.images << " images, " << fit.stars
            << " stars, residual RMS " << fit.rms_px << " px: fov_x_deg " << std::setprecision(6)
            << fit.camera.fov_x_deg;
  for (int p = 0; p < pipeline::kCameraParameters; ++p)
    std::cout << ", " << pipeline::camera_parameter_name(p) << " " << std::setprecision(p == 0 ? 2 : 4) << fit.value[p]
              << (fit.fixed[p] ? " (fixed)" : "");
  std::cout << "; " << fit.outliers << " outliers dropped\n  -> " << o.out << "\n";
  return 0;
}

}  // namespace

void add_calibrate_camera_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand(
      "calibrate-camera",
      "Fit focal length, principal point and lens distortion to the stars of sky images; write a sensor YAML");
  auto o = std::make_shared<CalibrateCameraOptions>();
  cmd->add_option("images", o->inputs, "Image files or folders")->required();
  cmd->add_option("--out", o->out, "Sensor YAML to write (the fitted values, their sigmas as comments)")->required();
  cmd->add_option("--sensor", o->sensor, "Sensor YAML with the nominal camera (default: assets/sensors/default.yaml)");
  cmd->add_option("--set", o->sets, "Override a sensor key, e.g. --set camera.fov_x_deg=11.4");
  cmd->add_option("--catalog", o->catalog, "Catalogue FITS (default: the built one)");
  cmd->add_option("--pattern-db", o->pattern_db, "Pattern database file (built when missing or stale)");
  cmd->add_option("--epoch", o->epoch, "UTC epoch for images without a date of their own");
  cmd->add_option("--fov-tolerance", o->fov_tolerance,
                  "The nominal field of view is known only within +- this fraction (e.g. 0.1; default: the sensor's "
                  "camera.fov_tolerance)")
      ->check(CLI::Range(0.0, 0.3));
  cmd->add_flag("--no-tangential", o->no_tangential, "Do not try the tangential terms p1, p2");
  out.push_back({cmd, [o] { return run_calibrate_camera(*o); }});
}

}  // namespace starfix::apps
