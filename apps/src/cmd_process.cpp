// `starfix process`: image files to attitudes, in sequence (tracking from frame to frame).
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>

#include "starfix/apps/cli_checks.hpp"
#include "starfix/apps/commands.hpp"
#include "starfix/apps/io_util.hpp"
#include "starfix/apps/job.hpp"
#include "starfix/apps/paths.hpp"
#include "starfix/apps/study_cli.hpp"
#include "starfix/core/bytes.hpp"
#include "starfix/core/units.hpp"
#include "starfix/core/work_queue.hpp"
#include "starfix/pipeline/attitude_pipeline.hpp"
#include "starfix/pipeline/calibration_file.hpp"
#include "starfix/pipeline/image_list.hpp"
#include "starfix/pipeline/process_rows.hpp"
#include "starfix/pipeline/sensor_options.hpp"
#include "starfix/pipeline/sequence.hpp"
#include "starfix/starid/centroid.hpp"

namespace starfix::apps {

namespace {

struct ProcessCliOptions {
  std::vector<std::string> inputs, sets;
  std::string out, sensor, catalog, pattern_db, mode = "auto", stars_out, refraction_out, calibration, epoch;
  std::string centroid = "gauss";
  double track_sigma_deg = 0.5;
  int pattern_stars = 0, max_candidates = 0;
  double fov_tolerance = -1.0;  // < 0: the sensor file's camera.fov_tolerance
  int verify_stars = -1;
};

int run_process(const ProcessCliOptions& o) {
  const SensorConfig sensor = load_command_sensor(o.sensor, o.sets);
  const pipeline::SolveMode mode = pipeline::parse_solve_mode(o.mode);
  const std::vector<std::string> images = pipeline::expand_image_list(o.inputs);
  std::vector<std::string> inputs = images;
  for (const std::string* f : {&o.calibration, &o.pattern_db, &o.sensor})
    if (!f->empty()) inputs.push_back(*f);
  refuse_output_over_input("--out", o.out, inputs);
  refuse_output_over_input("--stars-out", o.stars_out, inputs);
  refuse_output_over_input("--refraction-out", o.refraction_out, inputs);
  starid::IdentifyOptions io = pipeline::identify_options_for(sensor);
  if (o.pattern_stars > 0) io.pattern_stars = o.pattern_stars;
  if (o.max_candidates > 0) io.max_candidates = o.max_candidates;
  if (o.fov_tolerance >= 0.0) io.scale_tolerance = o.fov_tolerance;
  if (o.verify_stars >= 0) io.verify_stars = o.verify_stars;
  pipeline::AttitudePipeline pipe(
      sensor, pipeline::load_pipeline_resources(sensor, resolve_catalog(o.catalog), o.pattern_db, &std::cerr), io);
  pipe.set_centroid(o.centroid);
  if (!o.calibration.empty()) {
    auto c = std::make_shared<const starid::DetectorCalibration>(pipeline::read_calibration_fits(o.calibration));
    if (c->dark_dn.cols != sensor.camera.width_px || c->dark_dn.rows != sensor.camera.height_px)
      throw std::runtime_error(o.calibration + ": calibration of " + std::to_string(c->dark_dn.cols) + "x" +
                               std::to_string(c->dark_dn.rows) + " for a sensor of " +
                               std::to_string(sensor.camera.width_px) + "x" + std::to_string(sensor.camera.height_px));
    pipe.set_calibration(std::move(c));
  }
  std::optional<Epoch> epoch;
  if (!o.epoch.empty()) epoch = Epoch::parse_utc(o.epoch);
  pipeline::SequenceSolver sequence(pipe, mode, o.track_sigma_deg * std::numbers::pi / 180.0, epoch);
  if (sensor.camera.bayer)
    std::cerr << "process: camera.bayer: each image is a colour mosaic, reduced to luminance (R + 2G + B) / 4\n";

  // Frames in order on one process (each frame tracks from the one before); spread over the ranks of an MPI job,
  // where each frame is solved alone (lost in space), so that the rows do not depend on the layout.
  if (job_queue() && job_queue()->processes() > 1 && mode != pipeline::SolveMode::kLostInSpace)
    throw UsageError("on " + std::to_string(job_queue()->processes()) +
                     " MPI ranks, process solves each frame alone: give --mode lis (tracking chains every frame on "
                     "the one before, which one process does in order)");
  std::unique_ptr<WorkQueue> own = job_queue() ? nullptr : make_thread_queue(1);
  WorkQueue& queue = job_queue() ? *job_queue() : *own;
  std::vector<pipeline::ProcessRows> rows(images.size());
  Progress progress("process", images.size());
  std::size_t done = 0;
  queue.run(
      static_cast<int>(images.size()),
      [&](int, int item) {
        const std::string& path = images[static_cast<std::size_t>(item)];
        const pipeline::ProcessRows r = pipeline::process_rows(std::filesystem::path(path).filename().string(),
                                                               sequence.solve_file(path), sensor.camera.width_px);
        ByteWriter w;
        for (const std::string* t : {&r.csv, &r.stars, &r.refraction, &r.error, &r.note}) w.put_string(*t);
        w.put<bool>(r.solved);
        w.put<bool>(r.fallback_epoch);
        return w.take();
      },
      [&](int item, std::string bytes) {
        ByteReader in(bytes);
        pipeline::ProcessRows& r = rows[static_cast<std::size_t>(item)];
        for (std::string* t : {&r.csv, &r.stars, &r.refraction, &r.error, &r.note}) *t = in.get_string();
        r.solved = in.get<bool>();
        r.fallback_epoch = in.get<bool>();
        progress.step(++done);
      },
      [&](int item, const std::string& message) {
        pipeline::SequenceFrame failed;
        failed.error = message;
        const auto& path = images[static_cast<std::size_t>(item)];
        rows[static_cast<std::size_t>(item)] =
            pipeline::process_rows(std::filesystem::path(path).filename().string(), failed, sensor.camera.width_px);
        progress.step(++done);
      });
  if (!queue.is_root()) return 0;

  std::ostringstream csv, stars, refr;
  csv << pipeline::kProcessCsvHeader;
  stars << pipeline::kProcessStarsHeader;
  refr << pipeline::kProcessRefractionHeader;
  std::size_t solved = 0, failed_io = 0;
  bool warned_epoch = false;
  std::set<std::string> notes;
  for (std::size_t k = 0; k < images.size(); ++k) {
    const pipeline::ProcessRows& r = rows[k];
    const std::string name = std::filesystem::path(images[k]).filename().string();
    csv << r.csv;
    stars << r.stars;
    refr << r.refraction;
    solved += r.solved ? 1 : 0;
    if (!r.error.empty()) {
      std::cerr << "\nprocess: " << r.error << "\n";
      ++failed_io;
      continue;
    }
    if (r.fallback_epoch && !warned_epoch) {
      std::cerr << "\nprocess: warning: " << name << " has no date (FITS DATE-AVG/DATE-OBS, TIFF/EXIF date) and no "
                << "--epoch was given: apparent places use " << pipeline::kFallbackEpochUtc
                << " UTC, which can put the attitude off by up to 41\" (annual aberration); give --epoch\n";
      warned_epoch = true;
    }
    if (!r.note.empty() && notes.insert(r.note).second) std::cerr << "\nprocess: " << name << ": " << r.note << "\n";
  }
  write_text_atomic(o.out, csv.str());
  if (!o.stars_out.empty()) write_text_atomic(o.stars_out, stars.str());
  if (!o.refraction_out.empty()) write_text_atomic(o.refraction_out, refr.str());
  progress.finish(std::to_string(solved) + " of " + std::to_string(images.size()) + " frames solved, " +
                  std::to_string(failed_io) + " unreadable -> " + o.out);
  return failed_io ? 1 : 0;  // every readable frame has its row; an unreadable one fails the command
}

}  // namespace

void add_process_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd =
      parent.add_subcommand("process", "Images to attitudes: detection, identification, attitude with covariance");
  auto o = std::make_shared<ProcessCliOptions>();
  cmd->add_option("images", o->inputs, "Image files or folders (FITS frames carry epoch and velocity)")->required();
  cmd->add_option("--out", o->out, "Output CSV, one row per frame")->required();
  cmd->add_option("--sensor", o->sensor, "Sensor YAML");
  cmd->add_option("--set", o->sets, "Override a sensor key");
  cmd->add_option("--catalog", o->catalog, "Catalogue FITS (default: the built one)");
  cmd->add_option("--pattern-db", o->pattern_db, "Pattern database file (built when missing or stale)");
  cmd->add_option("--mode", o->mode,
                  "lis: lost-in-space every frame; track: from the previous solution; auto: track, "
                  "lost-in-space when tracking fails")
      ->check(CLI::IsMember({"lis", "track", "auto"}))
      ->capture_default_str();
  cmd->add_option("--track-sigma-deg", o->track_sigma_deg, "Prior attitude uncertainty between frames")
      ->capture_default_str();
  cmd->add_option("--pattern-stars", o->pattern_stars, "Brightest detections that form lost-in-space patterns");
  cmd->add_option("--max-candidates", o->max_candidates, "Patterns verified before a frame is given up");
  cmd->add_option("--verify-stars", o->verify_stars,
                  "Brightest detections matched in verification (default 0: all of them)")
      ->check(CLI::Range(0, 100000));
  cmd->add_option(
         "--fov-tolerance", o->fov_tolerance,
         "The sensor's field of view is known only within +- this fraction (e.g. 0.1): identification "
         "takes each pattern's scale, fits the focal length with the attitude and reports fov_x_deg (default: the "
         "sensor's camera.fov_tolerance)")
      ->check(CLI::Range(0.0, 0.3));
  cmd->add_option("--calibration", o->calibration,
                  "Dark and flat-field calibration FITS (starfix calibrate): applied to every frame first");
  cmd->add_option("--centroid", o->centroid,
                  "Centroider: gauss (a level, or the glow model where the background slopes), gauss_level, "
                  "gauss_plane, gauss_glow, gauss_free, iwc, cog, ... (docs/starid.md)")
      ->check(CLI::IsMember(starid::centroider_names()))
      ->capture_default_str();
  cmd->add_option("--stars-out", o->stars_out, "Per-star CSV: frame,id,x,y,residual_x_px,residual_y_px");
  cmd->add_option(
      "--refraction-out", o->refraction_out,
      "Refraction stars: frame,id,refraction_arcsec,sigma_arcsec,h_g_km,predicted_arcsec,h_a_km,x,y,ux,uy,uz");
  cmd->add_option("--epoch", o->epoch,
                  "UTC epoch (ISO-8601) for images that carry no date of their own (FITS DATE-AVG/DATE-OBS, TIFF/EXIF "
                  "date); without it such images use 2015-01-01T00:00:00 with a warning");
  out.push_back({cmd, [o] { return run_process(*o); }});
}

}  // namespace starfix::apps
