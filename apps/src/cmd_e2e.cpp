// `starfix e2e`: images in the loop of the navigator, beside the same trials with simulated measurements.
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
struct E2eOptions {
  std::string scenario, catalog, rasterizer;
  std::vector<std::string> overrides;
  bool no_plots = false;
  sim::E2eStudyOptions study = [] {
    sim::E2eStudyOptions s;
    s.out_dir = "e2e";
    s.trials = 10;
    return s;
  }();
};

int run_e2e(const E2eOptions& o) {
  config::Scenario sc = load_command_scenario(o.scenario, o.overrides);
  const SensorConfig sensor = config::load_sensor_config(sc.sensor_file);
  if (!o.rasterizer.empty()) sc.rasterizer = o.rasterizer;
  sc.rasterizer = choose_rasterizer(sc.rasterizer, sensor, std::cerr);
  const std::string catalog = resolve_catalog(o.catalog);
  sim::E2eStudyOptions study = o.study;
  // The images' catalogue, pattern database and calibration frames do not depend on the trajectory: loaded while it
  // is solved (~1.5 s of a one-trial run).
  study.resources = sim::start_image_resources(sensor, catalog, study.pattern_db_path, sc);
  std::cerr << "e2e: solving the trajectory (" << sc.path << ")\n";
  const sim::StudySetup setup = sim::prepare_study(std::move(sc), sensor, catalog);
  std::cerr << "e2e: " << sim::window_summary(setup.truth) << "\n";
  study.queue = job_queue();
  const sim::E2eStudyResult r = sim::run_e2e_study(setup, study, terminal_observer());
  if (!job_root()) return 0;
  if (const std::string stats = job_queue() ? job_queue()->stats() : ""; !stats.empty()) std::cerr << stats << "\n";
  std::cout << "\n"
            << r.table << "\n"
            << r.frames_report << "\n"
            << (o.no_plots ? std::string("plots skipped (--no-plots)") : plot_nav(o.study.out_dir)) << "; report "
            << o.study.out_dir << "/report.md\n";
  return 0;
}

}  // namespace

void add_e2e_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand(
      "e2e", "Images in the loop: render and process every star-sensor frame of the scenario and navigate with them");
  auto o = std::make_shared<E2eOptions>();
  cmd->add_option("--scenario", o->scenario, "Scenario YAML (default: assets/scenarios/default.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->study.out_dir, "Output folder")->capture_default_str();
  cmd->add_option("--trials", o->study.trials, "Monte Carlo trials")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", o->study.seed, "Seed of the trials")->check(seed_check())->capture_default_str();
  cmd->add_option("--case", o->study.case_name, "sins, cns, rcns or all")
      ->check(CLI::IsMember({"sins", "cns", "rcns", "all"}))
      ->capture_default_str();
  cmd->add_option("--constraint", o->study.constraint, "Weightlessness constraint: on, off or both")
      ->check(CLI::IsMember({"on", "off", "both"}))
      ->capture_default_str();
  cmd->add_option("--threads", o->study.threads, "Worker threads (default: all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("--png-trials", o->study.png_trials, "Trials whose first frame per window is saved annotated")
      ->capture_default_str();
  cmd->add_option("--catalog", o->catalog, "Catalogue FITS (default: the built one)");
  cmd->add_option("--set", o->overrides, "Override a scenario key");
  add_rasterizer_option(*cmd, o->rasterizer)->default_str("the scenario's star_sensor.images.rasterizer");
  cmd->add_flag("--resume", o->study.resume, "Keep the trials already processed in OUT/trials");
  cmd->add_flag("!--no-simulated", o->study.simulated, "Skip the simulated-measurement rows");
  cmd->add_flag("--no-plots", o->no_plots, "Write the CSV files, the report and the frames only (no matplotlib)");
  out.push_back({cmd, [o] { return run_e2e(*o); }});
}

}  // namespace starfix::apps
