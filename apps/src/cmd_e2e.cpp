// `starfix e2e`: images in the loop of the navigator, beside the same trials with simulated measurements.
#include <iostream>

#include "starfix/apps/cli_checks.hpp"
#include "starfix/apps/commands.hpp"
#include "starfix/apps/io_util.hpp"
#include "starfix/apps/paths.hpp"
#include "starfix/apps/study_cli.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/sim/runs.hpp"

namespace starfix::apps {
namespace {

struct E2eOptions {
  std::string scenario, out = "e2e", case_name = "all", constraint = "both", catalog;
  std::vector<std::string> overrides;
  int trials = 10, threads = 0, png_trials = 1;
  std::uint64_t seed = 1;
  bool resume = false, simulated = true;
};

int run_e2e(const E2eOptions& o) {
  config::Scenario sc = load_command_scenario(o.scenario, o.overrides);
  const SensorConfig sensor = config::load_sensor_config(sc.sensor_file);
  std::cerr << "e2e: solving the trajectory (" << sc.path << ")\n";
  const sim::StudySetup setup = sim::prepare_study(std::move(sc), sensor, resolve_catalog(o.catalog));
  std::cerr << "e2e: " << sim::window_summary(setup.truth) << "\n";
  sim::E2eStudyOptions so;
  so.out_dir = o.out;
  so.case_name = o.case_name;
  so.constraint = o.constraint;
  so.trials = o.trials;
  so.threads = o.threads;
  so.seed = o.seed;
  so.png_trials = o.png_trials;
  so.resume = o.resume;
  so.simulated = o.simulated;
  const sim::E2eStudyResult r = sim::run_e2e_study(setup, so, terminal_observer());
  std::cout << "\n"
            << r.table << "\n"
            << r.frames_report << "\n"
            << plot_nav(o.out) << "; report " << o.out << "/report.md\n";
  return 0;
}

}  // namespace

void add_e2e_command(CLI::App& parent, CommandList& out) {
  CLI::App* cmd = parent.add_subcommand(
      "e2e", "Images in the loop: render and process every star-sensor frame of the scenario and navigate with them");
  auto o = std::make_shared<E2eOptions>();
  cmd->add_option("--scenario", o->scenario, "Scenario YAML (default: assets/scenarios/default.yaml)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "Output folder")->capture_default_str();
  cmd->add_option("--trials", o->trials, "Monte Carlo trials")->check(CLI::Range(1, 100000))->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the trials")->check(seed_check())->capture_default_str();
  cmd->add_option("--case", o->case_name, "sins, cns, rcns or all")
      ->check(CLI::IsMember({"sins", "cns", "rcns", "all"}))
      ->capture_default_str();
  cmd->add_option("--constraint", o->constraint, "Weightlessness constraint: on, off or both")
      ->check(CLI::IsMember({"on", "off", "both"}))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Worker threads (default: all cores)")->check(CLI::Range(0, 256));
  cmd->add_option("--png-trials", o->png_trials, "Trials whose first frame per window is saved annotated")
      ->capture_default_str();
  cmd->add_option("--catalog", o->catalog, "Catalogue FITS (default: the built one)");
  cmd->add_option("--set", o->overrides, "Override a scenario key");
  cmd->add_flag("--resume", o->resume, "Keep the trials already processed in OUT/trials");
  cmd->add_flag("!--no-simulated", o->simulated, "Skip the simulated-measurement rows");
  out.push_back({cmd, [o] { return run_e2e(*o); }});
}

}  // namespace starfix::apps
