// `starfix nav`: Monte Carlo of the constrained SINS information filter with simulated star-sensor measurements.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "starfix/apps/commands.hpp"
#include "starfix/apps/config.hpp"
#include "starfix/apps/io_util.hpp"
#include "starfix/apps/nav_run.hpp"
#include "starfix/apps/paths.hpp"
#include "starfix/core/camera.hpp"

namespace starfix::apps {
namespace {

namespace fs = std::filesystem;

struct NavOptions {
  std::string scenario, out = "nav", case_name = "all", constraint = "both", catalog;
  std::vector<std::string> overrides;
  int trials = 100, threads = 0;
  std::uint64_t seed = 1;
  bool calibrate = false, linear_twin = false;
};

int run_nav(const NavOptions& o) {
  const Scenario sc = load_scenario(o.scenario, o.overrides);
  const SensorConfig sensor = load_sensor_config(sc.sensor_file);
  const CameraModel camera(sensor.camera);
  std::cerr << "nav: solving the trajectory (" << sc.path << ")\n";
  const std::string catalog_path = o.catalog.empty() ? default_catalog_path() : o.catalog;
  const auto stars = catalogue_directions(catalog_path, Epoch::parse_utc(sc.trajectory.launch_utc), sc.star_mag_limit);
  const nav::Trajectory truth =
      nav::generate_trajectory(sc.trajectory, camera, refraction_information_score(stars, sc, sensor));
  const auto& b = truth.burnout;
  std::cout << std::fixed << std::setprecision(1) << "trajectory: lift-off thrust " << b.thrust_accel0_mps2
            << " m/s^2, burnout pitch " << b.burnout_elevation_deg << " deg, burnout " << b.burnout_altitude_km
            << " km at " << b.burnout_speed_mps << " m/s; " << b.altitude_at_100s_km << " km at 100 s; apogee "
            << b.apogee_km << " km; range " << b.range_km << " km; " << b.end_altitude_km << " km at "
            << sc.trajectory.end_s << " s\n";
  std::cout << window_summary(truth) << "\n";

  if (o.calibrate) {
    const Calibration cal = calibrate_initial_errors(truth, sc.nav);
    std::cout << std::setprecision(1) << "initial errors reproducing the paper's inertial-only rows:\n"
              << "initial_errors:\n  position_m: " << cal.initial.position_m << "\n  velocity_mps: "
              << std::setprecision(3) << cal.initial.velocity_mps << "  # as configured\n  attitude_arcsec: "
              << std::setprecision(1) << cal.initial.attitude_arcsec
              << "\npredicted stand-alone RMSE at the end: " << cal.pos_m << " m, " << std::setprecision(3)
              << cal.vel_mps << " m/s, " << std::setprecision(2) << cal.att_arcsec
              << "\" (paper 3148.73 m, 3.7982 m/s, 39.562\")\npredicted constrained RMSE at the end: "
              << std::setprecision(1) << cal.constrained_pos_m << " m, " << std::setprecision(3)
              << cal.constrained_vel_mps << " m/s (paper 1712.02 m, 1.1354 m/s)\n";
    return 0;
  }

  fs::create_directories(o.out);
  const auto rows = table_rows(o.case_name, o.constraint);
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const nav::SourceFactory factory = simulated_sensor_factory(truth, stars, sc, sensor);

  std::vector<SummaryRow> summary;
  for (const auto& [c, con] : rows) {
    const std::string stem = nav::to_string(c) + "_" + (con ? "on" : "off");
    Progress progress("nav " + stem, static_cast<std::size_t>(o.trials));
    nav::NavConfig cfg = sc.nav;
    cfg.linear_twin = o.linear_twin;
    nav::MonteCarloResult mc = nav::run_monte_carlo(truth, cfg, c, con, o.trials, o.seed, factory, threads,
                                                    [&](int done) { progress.step(static_cast<std::size_t>(done)); });
    std::ostringstream note;
    note << std::setprecision(3) << mc.seconds << " s";
    progress.finish(note.str());
    write_series(o.out, stem, mc);
    summary.push_back({"simulated", std::move(mc)});
    // Rewritten after every row, so an interrupted run keeps what it finished.
    write_text_atomic(o.out + "/summary.csv", summary_csv(summary));
  }
  write_truth_csv(o.out + "/truth.csv", truth, 10.0);
  const std::string table = summary_table(summary);
  std::ostringstream report;
  report << "# starfix nav\n\nScenario `" << sc.path << "`, " << o.trials << " trials per row, seed " << o.seed
         << ". RMSE over trials of the error norm at " << sc.trajectory.end_s << " s.\n\n"
         << table;
  write_text_atomic(o.out + "/report.md", report.str());
  std::cout << "\n" << table << "\n" << plot_nav(o.out) << "; outputs in " << o.out << "/\n";
  return 0;
}

}  // namespace

void add_nav_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand(
      "nav", "Monte Carlo of the constrained SINS information filter with simulated star-sensor measurements");
  auto o = std::make_shared<NavOptions>();
  cmd->add_option("--scenario", o->scenario, "Scenario YAML (default: assets/scenarios/default.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--case", o->case_name, "sins, cns, rcns or all (with --constraint both: the paper's six rows)")
      ->check(CLI::IsMember({"sins", "cns", "rcns", "all"}))
      ->capture_default_str();
  cmd->add_option("--constraint", o->constraint, "Weightlessness constraint: on, off or both")
      ->check(CLI::IsMember({"on", "off", "both"}))
      ->capture_default_str();
  cmd->add_option("--trials", o->trials, "Monte Carlo trials per row")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the trials")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Worker threads (default: all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("--out", o->out, "Output folder")->capture_default_str();
  cmd->add_option("--catalog", o->catalog, "Catalogue FITS (default: the built one)");
  cmd->add_option("--set", o->overrides, "Override a scenario key, e.g. --set filter.step_s=0.05");
  cmd->add_flag("--linear-twin", o->linear_twin,
                "Run beside each trial a linear world with the filter's own model, consistent by construction, and "
                "compute the share of trials an exactly consistent filter keeps within 3 sigma at every window end: "
                "the references for the filter's share (slower)");
  cmd->add_flag("--calibrate", o->calibrate,
                "Print the initial position and attitude errors that make stand-alone SINS (without and with the constraint) reproduce the paper's first two rows, and stop");
  out.push_back({cmd, [o] { return run_nav(*o); }});
}

}  // namespace starfix::apps
