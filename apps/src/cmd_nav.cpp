// `starfix nav`: Monte Carlo of the constrained SINS information filter with simulated star-sensor measurements.
#include <iomanip>
#include <iostream>

#include "starfix/apps/cli_checks.hpp"
#include "starfix/apps/commands.hpp"
#include "starfix/apps/io_util.hpp"
#include "starfix/apps/job.hpp"
#include "starfix/apps/paths.hpp"
#include "starfix/apps/study_cli.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/sim/runs.hpp"

namespace starfix::apps {
namespace {

// The options bind straight to the study's settings.
struct NavOptions {
  std::string scenario, catalog;
  std::vector<std::string> overrides;
  bool calibrate = false, no_plots = false;
  sim::NavStudyOptions study;
};

int run_nav(const NavOptions& o) {
  config::Scenario sc = load_command_scenario(o.scenario, o.overrides);
  const SensorConfig sensor = config::load_sensor_config(sc.sensor_file);
  std::cerr << "nav: solving the trajectory (" << sc.path << ")\n";
  const sim::StudySetup setup = sim::prepare_study(std::move(sc), sensor, resolve_catalog(o.catalog));
  const auto& b = setup.truth.burnout;
  std::cout << std::fixed << std::setprecision(1) << "trajectory: lift-off thrust " << b.thrust_accel0_mps2
            << " m/s^2, burnout pitch " << b.burnout_elevation_deg << " deg, burnout " << b.burnout_altitude_km
            << " km at " << b.burnout_speed_mps << " m/s; " << b.altitude_at_100s_km << " km at 100 s; apogee "
            << b.apogee_km << " km; range " << b.range_km << " km; " << b.end_altitude_km << " km at "
            << setup.scenario.trajectory.end_s << " s\n";
  std::cout << sim::window_summary(setup.truth) << "\n";

  if (o.calibrate) {
    const sim::Calibration cal = sim::calibrate_initial_errors(setup.truth, setup.scenario.nav);
    std::cout << std::setprecision(1) << "initial errors reproducing the paper's inertial-only rows:\n"
              << "initial_errors:\n  position_m: " << cal.initial.position_m
              << "\n  velocity_mps: " << std::setprecision(3) << cal.initial.velocity_mps
              << "  # as configured\n  attitude_arcsec: " << std::setprecision(1) << cal.initial.attitude_arcsec
              << "\npredicted stand-alone RMSE at the end: " << cal.pos_m << " m, " << std::setprecision(3)
              << cal.vel_mps << " m/s, " << std::setprecision(2) << cal.att_arcsec
              << "\" (paper 3148.73 m, 3.7982 m/s, 39.562\")\npredicted constrained RMSE at the end: "
              << std::setprecision(1) << cal.constrained_pos_m << " m, " << std::setprecision(3)
              << cal.constrained_vel_mps << " m/s (paper 1712.02 m, 1.1354 m/s)\n";
    return 0;
  }
  sim::NavStudyOptions study = o.study;
  study.queue = job_queue();
  const sim::StudyResult r = sim::run_nav_study(setup, study, terminal_observer());
  if (!job_root()) return 0;
  if (const std::string stats = job_queue() ? job_queue()->stats() : ""; !stats.empty()) std::cerr << stats << "\n";
  std::cout << "\n"
            << r.table << "\n"
            << (o.no_plots ? std::string("plots skipped (--no-plots)") : plot_nav(o.study.out_dir)) << "; outputs in "
            << o.study.out_dir << "/\n";
  return 0;
}

}  // namespace

void add_nav_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand(
      "nav", "Monte Carlo of the constrained SINS information filter with simulated star-sensor measurements");
  auto o = std::make_shared<NavOptions>();
  cmd->add_option("--scenario", o->scenario, "Scenario YAML (default: assets/scenarios/default.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--case", o->study.case_name, "sins, cns, rcns or all (with --constraint both: the paper's six rows)")
      ->check(CLI::IsMember({"sins", "cns", "rcns", "all"}))
      ->capture_default_str();
  cmd->add_option("--constraint", o->study.constraint, "Weightlessness constraint: on, off or both")
      ->check(CLI::IsMember({"on", "off", "both"}))
      ->capture_default_str();
  cmd->add_option("--trials", o->study.trials, "Monte Carlo trials per row")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", o->study.seed, "Seed of the trials")->check(seed_check())->capture_default_str();
  cmd->add_option("--threads", o->study.threads, "Worker threads (default: all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("--out", o->study.out_dir, "Output folder")->capture_default_str();
  cmd->add_option("--catalog", o->catalog, "Catalogue FITS (default: the built one)");
  cmd->add_flag("--no-plots", o->no_plots, "Write the CSV files and the table only (no matplotlib)");
  cmd->add_option("--set", o->overrides, "Override a scenario key, e.g. --set filter.step_s=0.05");
  cmd->add_flag("--linear-twin", o->study.linear_twin,
                "Run beside each trial a linear world with the filter's own model, consistent by construction, and "
                "compute the share of trials an exactly consistent filter keeps within 3 sigma at every window end: "
                "the references for the filter's share (slower)");
  cmd->add_flag("--calibrate", o->calibrate,
                "Print the initial position and attitude errors that make stand-alone SINS (without and with the "
                "constraint) reproduce the paper's first two rows, and stop");
  out.push_back({cmd, [o] { return run_nav(*o); }});
}

}  // namespace starfix::apps
