#include <filesystem>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>

#include "starfix/apps/cli_checks.hpp"
#include "starfix/apps/commands.hpp"
#include "starfix/apps/io_util.hpp"
#include "starfix/apps/job.hpp"
#include "starfix/apps/paths.hpp"
#include "starfix/apps/study_cli.hpp"
#include "starfix/catalog/io.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/core/work_queue.hpp"
#include "starfix/render/frame_renderer.hpp"
#include "starfix/sim/poses.hpp"
#include "starfix/sim/render_batch.hpp"

namespace starfix::apps {

namespace {

namespace fs = std::filesystem;

struct RenderCliOptions {
  std::string sensor, poses, out, catalog, epoch = "2015-01-01T00:00:00", rasterizer = "auto";
  std::vector<std::string> sets;
  int random = 0;
  std::uint64_t seed = 1;
  double mag_max = 8.0, false_mag_min = 3.0, false_mag_max = 7.0;
  int false_stars = 0;
  bool no_smear = false, no_noise = false, no_earth = false, png = false, resume = false;
  bool limb = false;
  double altitude_km = 1000.0, limb_height_km = 35.0, limb_offset_px = 0.0;
  double sky_e = 0.0, sky_gradient_e = 0.0;
};

// A frame to render: its pose, or the reason its pose-file row was rejected.
struct Job {
  std::optional<render::Pose> pose;
  std::string error;  // names the pose file and line
};

sim::BatchFrame failed_frame(const std::string& message) {
  sim::BatchFrame f;
  f.message = message;
  return f;
}

int run_render(const RenderCliOptions& o) {
  if (o.poses.empty() == (o.random == 0)) throw UsageError("give exactly one of --poses FILE or --random N");
  const SensorConfig sensor = load_command_sensor(o.sensor, o.sets);
  const std::string catalog_path = resolve_catalog(o.catalog);
  const catalog::Catalog cat = catalog::read_catalog_fits(catalog_path);
  const catalog::SkyIndex index(cat);

  // Random poses are drawn from (seed, frame) when a frame needs one, so that --random 10000000 holds none of them.
  std::vector<sim::PoseRow> rows;
  std::function<Job(std::size_t)> job_at;
  std::size_t n = static_cast<std::size_t>(o.random);
  if (!o.poses.empty()) {
    rows = sim::read_pose_csv(o.poses);
    if (rows.empty()) throw std::runtime_error(o.poses + ": no pose rows (a header alone)");
    n = rows.size();
    job_at = [&](std::size_t k) {
      const sim::PoseRow& r = rows[k];
      return Job{r.pose, o.poses + ":" + std::to_string(r.line) + ": " + r.error};
    };
  } else {
    const Epoch t = Epoch::parse_utc(o.epoch);
    const CameraModel camera(sensor.camera);
    job_at = [&, t, camera](std::size_t k) {
      return Job{
          o.limb ? sim::limb_pose(o.seed, k, t, o.altitude_km * 1e3, o.limb_height_km * 1e3, o.limb_offset_px, camera)
                 : sim::random_pose(o.seed, k, t),
          ""};
    };
  }

  const std::string rasterizer = choose_rasterizer(o.rasterizer, sensor, std::cerr);
  render::RenderOptions ro;
  ro.mag_max = o.mag_max;
  ro.false_stars = o.false_stars;
  ro.false_mag_min = o.false_mag_min;
  ro.false_mag_max = o.false_mag_max;
  ro.smear = !o.no_smear;
  ro.noise = !o.no_noise;
  ro.earth = !o.no_earth;
  ro.sky_background_e = o.sky_e;
  ro.sky_gradient_e = o.sky_gradient_e;
  // Frames are spread over the ranks of an MPI job (one process: one after the other); each process renders with
  // a batch of its own, the root writes index.csv in frame order as the frames come in.
  std::unique_ptr<WorkQueue> own = job_queue() ? nullptr : make_thread_queue(1);
  WorkQueue& queue = job_queue() ? *job_queue() : *own;
  std::unique_ptr<sim::RenderBatch> batch;
  fs::create_directories(o.out);
  const std::string index_path = (fs::path(o.out) / "index.csv").string();
  std::optional<sim::BatchIndexWriter> index_csv;
  if (queue.is_root()) index_csv.emplace(index_path);
  Progress progress("render", n);
  std::size_t done = 0, rendered = 0, skipped = 0, failed = 0, redone = 0;
  const auto collect = [&](std::size_t k, const sim::BatchFrame& f) {
    const Job job = job_at(k);
    index_csv->add(k, f, job.pose);
    if (!f.ok) {
      std::cerr << "\nrender: "
                << (job.pose ? "frame " + std::to_string(k) + " failed: "
                             : "skipping frame " + std::to_string(k) + ": ")
                << f.message << "\n";
      ++failed;
    } else {
      ++(f.resumed ? skipped : rendered);
      // Frames kept from an earlier run, ahead of any rendered here, take no time: the rate counts from the last.
      if (f.resumed && rendered == 0 && failed == 0) progress.resumed(done + 1);
      if (!f.redone.empty()) {
        std::cerr << "\nrender: " << sim::batch_frame_name(k) << " was not whole, rendered again: " << f.redone << "\n";
        ++redone;
      }
    }
    progress.step(++done);
  };
  queue.run(
      static_cast<int>(n),
      [&](int, int item) {
        const auto k = static_cast<std::size_t>(item);
        const Job job = job_at(k);
        if (!job.pose) return sim::encode_batch_frame(failed_frame(job.error));
        if (!batch) batch = std::make_unique<sim::RenderBatch>(sensor, index, rasterizer, ro, o.out, o.seed, o.png);
        return sim::encode_batch_frame(batch->render(k, *job.pose, o.resume));
      },
      [&](int item, std::string bytes) { collect(static_cast<std::size_t>(item), sim::decode_batch_frame(bytes)); },
      [&](int item, const std::string& message) { collect(static_cast<std::size_t>(item), failed_frame(message)); });
  if (!queue.is_root()) return 0;

  index_csv->commit();
  std::ostringstream summary;
  summary << rendered << " rendered" << (redone ? " (" + std::to_string(redone) + " of them again: not whole)" : "")
          << ", " << skipped << " already complete, " << failed << " failed; index: " << index_path;
  progress.finish(summary.str());
  return failed ? 1 : 0;
}

}  // namespace

void add_render_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand(
      "render", "Render star-sensor frames (FITS with WCS and truth) from poses or at random attitudes");
  auto o = std::make_shared<RenderCliOptions>();
  cmd->add_option("--sensor", o->sensor, "Sensor YAML (default: assets/sensors/default.yaml)");
  cmd->add_option("--set", o->sets, "Override a sensor key, e.g. --set optics.psf_sigma_px=0.6");
  cmd->add_option("--poses", o->poses,
                  "Pose CSV: time_utc,qw,qx,qy,qz,rx_m,ry_m,rz_m,vx_mps,vy_mps,vz_mps[,wx_rad_s,wy_rad_s,wz_rad_s]");
  cmd->add_option("--random", o->random, "Render N frames at uniformly random attitudes")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--seed", o->seed, "Seed of the random attitudes and of the frames' noise")
      ->check(seed_check())
      ->capture_default_str();
  cmd->add_option("--epoch", o->epoch, "UTC epoch of random frames (geocentric observer at rest)")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--catalog", o->catalog, "Catalogue FITS (default: the built one)");
  cmd->add_option("--mag-max", o->mag_max, "Faintest catalogue star drawn")
      ->check(finite_range(-2.0, 30.0))
      ->capture_default_str();
  cmd->add_option("--sky-e", o->sky_e, "Sky background, electrons per pixel per exposure at the image centre")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--sky-gradient-e", o->sky_gradient_e,
                  "Change of the sky background across the image width (e-/px), in a direction drawn per frame")
      ->check(CLI::Range(-1e6, 1e6));
  cmd->add_option("--false-stars", o->false_stars, "Objects per frame that are not in the catalogue")
      ->check(CLI::Range(0, 10000));
  cmd->add_option("--false-mag-min", o->false_mag_min, "Brightest false star")->capture_default_str();
  cmd->add_option("--false-mag-max", o->false_mag_max, "Faintest false star")
      ->check(finite_range(-2.0, 30.0))
      ->capture_default_str();
  cmd->add_flag("--limb", o->limb,
                "With --random: frames looking at the Earth's limb from random positions at --altitude-km on circular "
                "orbits, random azimuths, the image centre grazing at --limb-height-km");
  cmd->add_option("--altitude-km", o->altitude_km, "Altitude of --limb frames")->capture_default_str();
  cmd->add_option("--limb-height-km", o->limb_height_km, "Tangent height at the image centre (--limb)")
      ->capture_default_str();
  cmd->add_option("--limb-offset-px", o->limb_offset_px, "Move the limb this many rows below the centre (--limb)")
      ->capture_default_str();
  cmd->add_flag("--no-smear", o->no_smear, "Ignore the angular rate during the exposure");
  cmd->add_flag("--no-noise", o->no_noise, "Expected signal only (no detector noise)");
  cmd->add_flag("--no-earth", o->no_earth,
                "No Earth in the image: no disk, occultation or refraction (the same --limb poses as a reference)");
  cmd->add_flag("--png", o->png, "Also write 8-bit PNG previews");
  cmd->add_flag("--resume", o->resume, "Skip frames whose FITS file is already complete");
  add_rasterizer_option(*cmd, o->rasterizer);
  out.push_back({cmd, [o] { return run_render(*o); }});
}

}  // namespace starfix::apps
