// `starfix e2e`: images in the loop of the navigator, beside the same trials with simulated measurements.
#include <atomic>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <numbers>
#include <sstream>
#include <thread>

#include "starfix/apps/commands.hpp"
#include "starfix/apps/config.hpp"
#include "starfix/apps/e2e.hpp"
#include "starfix/apps/io_util.hpp"
#include "starfix/apps/nav_run.hpp"
#include "starfix/apps/paths.hpp"
#include "starfix/nav/simulated_sensor.hpp"

namespace starfix::apps {
namespace {

namespace fs = std::filesystem;
constexpr double kArcsec = std::numbers::pi / 180.0 / 3600.0;

struct E2eOptions {
  std::string scenario, out = "e2e", case_name = "all", constraint = "both", catalog;
  std::vector<std::string> overrides;
  int trials = 10, threads = 0, png_trials = 1;
  std::uint64_t seed = 1;
  bool resume = false, simulated = true;
};

std::string frames_csv(const std::vector<std::shared_ptr<const TrialImages>>& trials) {
  std::ostringstream os;
  os << "trial,window,t_s,status,mode,n_detected,n_matched,n_refraction,err_x_arcsec,err_y_arcsec,err_roll_arcsec,"
        "sigma_x_arcsec,sigma_y_arcsec,sigma_roll_arcsec,render_ms,process_ms\n"
     << std::setprecision(6);
  for (const auto& t : trials)
    for (const auto& f : t->frames)
      os << f.trial << ',' << f.window + 1 << ',' << f.t_s << ',' << f.status << ',' << f.mode << ',' << f.n_detected
         << ',' << f.n_matched << ',' << f.n_refraction << ',' << f.error_arcsec.x() << ',' << f.error_arcsec.y() << ','
         << f.error_arcsec.z() << ',' << f.sigma_arcsec.x() << ',' << f.sigma_arcsec.y() << ',' << f.sigma_arcsec.z()
         << ',' << f.render_ms << ',' << f.process_ms << '\n';
  return os.str();
}

// Frame statistics for the report: what the image pipeline delivered against what the simulator assumes.
std::string frame_report(const std::vector<std::shared_ptr<const TrialImages>>& trials, const Scenario& sc,
                         const nav::Trajectory& truth) {
  double n = 0, ok = 0, e_cross2 = 0, e_roll2 = 0, s_cross2 = 0, s_roll2 = 0, refr = 0, render = 0, process = 0,
         nees = 0;
  for (const auto& t : trials)
    for (const auto& f : t->frames) {
      ++n;
      render += f.render_ms;
      process += f.process_ms;
      if (f.status != "ok") continue;
      ++ok;
      e_cross2 += 0.5 * (f.error_arcsec.x() * f.error_arcsec.x() + f.error_arcsec.y() * f.error_arcsec.y());
      e_roll2 += f.error_arcsec.z() * f.error_arcsec.z();
      s_cross2 += 0.5 * (f.sigma_arcsec.x() * f.sigma_arcsec.x() + f.sigma_arcsec.y() * f.sigma_arcsec.y());
      s_roll2 += f.sigma_arcsec.z() * f.sigma_arcsec.z();
      refr += f.n_refraction;
      nees += f.error_arcsec.cwiseQuotient(f.sigma_arcsec).squaredNorm();  // diagonal approximation
    }
  std::ostringstream os;
  os << std::fixed << std::setprecision(3)
     << "| frames | solved | attitude error cross / roll (\") | reported sigma cross / roll (\") "
     << "| simulator assumes | refraction stars per frame | render / process (ms per frame) "
        "|\n|---|---|---|---|---|---|---|\n"
     << "| " << static_cast<long long>(n) << " | " << static_cast<long long>(ok) << " | "
     << std::sqrt(e_cross2 / std::max(1.0, ok)) << " / " << std::sqrt(e_roll2 / std::max(1.0, ok)) << " | "
     << std::sqrt(s_cross2 / std::max(1.0, ok)) << " / " << std::sqrt(s_roll2 / std::max(1.0, ok)) << " | "
     << sc.simulated.sigma_cross_arcsec << " / " << sc.simulated.sigma_roll_arcsec << " | " << refr / std::max(1.0, ok)
     << " | " << render / std::max(1.0, n) << " / " << process / std::max(1.0, n)
     << " |\n\nAttitude NEES per frame (diagonal): " << nees / std::max(1.0, ok) << " (3 expected).\n";
  const RefractionTable atmosphere;
  RefractionErrorStats refraction;
  for (const auto& t : trials) refraction.add(refraction_error_stats(*t, truth, atmosphere));
  os << "\nRefraction stars against the truth at the true pose: " << refraction.stars
     << " star-frames, normalised error RMS " << refraction.rms_normalised << "; over " << refraction.star_windows
     << " star-windows of " << std::setprecision(1) << refraction.mean_frames << " frames on average, RMS of sum(e) / "
     << "sqrt(N) " << std::setprecision(3) << refraction.rms_window_z << " (1 if independent): a common part of "
     << refraction.common_sigma << " sigma per star and window. Mean error " << refraction.mean_normalised
     << " sigma; between two stars of a window, mean product of their window means " << std::setprecision(4)
     << refraction.cross_star << " sigma^2 (0 if each star's common part is its own).\n";
  return os.str();
}

int run_e2e(const E2eOptions& o) {
  const Scenario sc = load_scenario(o.scenario, o.overrides);
  const SensorConfig sensor = load_sensor_config(sc.sensor_file);
  const CameraModel camera(sensor.camera);
  const std::string catalog_path = o.catalog.empty() ? default_catalog_path() : o.catalog;
  std::cerr << "e2e: solving the trajectory (" << sc.path << ")\n";
  const auto stars = catalogue_directions(catalog_path, Epoch::parse_utc(sc.trajectory.launch_utc), sc.star_mag_limit);
  const nav::Trajectory truth =
      nav::generate_trajectory(sc.trajectory, camera, refraction_information_score(stars, sc, sensor));
  std::cerr << "e2e: " << window_summary(truth) << "\n";
  const auto epochs = star_epochs(truth, sc.nav.star_rate_hz);
  const std::string trial_dir = o.out + "/trials", png_dir = o.out + "/frames";
  fs::create_directories(trial_dir);
  fs::create_directories(png_dir);
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  // 1. Images: render and process every epoch of every trial (resumable, one file per trial).
  std::vector<std::shared_ptr<const TrialImages>> images(static_cast<std::size_t>(o.trials));
  std::vector<std::uint64_t> seeds(static_cast<std::size_t>(o.trials));
  for (int i = 0; i < o.trials; ++i)
    seeds[static_cast<std::size_t>(i)] = nav::trial_seed(o.seed, static_cast<std::uint64_t>(i));
  auto trial_file = [&](int i) {
    std::ostringstream name;
    name << trial_dir << "/trial_" << std::setw(4) << std::setfill('0') << i << ".csv";
    return name.str();
  };
  std::vector<std::string> run_keys(static_cast<std::size_t>(o.trials));
  for (int i = 0; i < o.trials; ++i)
    run_keys[static_cast<std::size_t>(i)] = trial_run_key(sc, catalog_path, truth, seeds[static_cast<std::size_t>(i)]);
  int resumed = 0, stale = 0;
  if (o.resume)
    for (int i = 0; i < o.trials; ++i) {
      bool other_run = false;
      if (auto t = load_trial_images(trial_file(i), run_keys[static_cast<std::size_t>(i)], &other_run)) {
        images[static_cast<std::size_t>(i)] = std::make_shared<const TrialImages>(std::move(*t));
        ++resumed;
      }
      stale += other_run ? 1 : 0;
    }
  if (stale > 0)
    std::cerr << "e2e: " << stale << " trial files of another run (sensor, poses, calibration or seed differ) are "
              << "rendered again\n";
  Progress progress("e2e images (" + std::to_string(epochs.size()) + " frames per trial)",
                    static_cast<std::size_t>(o.trials));
  std::atomic<int> next{0}, done{resumed};
  std::mutex mutex;
  std::exception_ptr failure;
  auto worker = [&] {
    try {
      std::unique_ptr<ImageLoop> loop;
      {
        std::lock_guard lock(mutex);  // the first builds the pattern database file, the others load it
        loop = std::make_unique<ImageLoop>(sensor, catalog_path, truth, sc);
      }
      for (int i = next++; i < o.trials; i = next++) {
        if (images[static_cast<std::size_t>(i)]) continue;
        auto t = std::make_shared<TrialImages>(
            loop->run(i, seeds[static_cast<std::size_t>(i)], i < o.png_trials ? png_dir : std::string()));
        save_trial_images(trial_file(i), *t, run_keys[static_cast<std::size_t>(i)]);
        std::lock_guard lock(mutex);
        images[static_cast<std::size_t>(i)] = t;
        progress.step(static_cast<std::size_t>(++done));
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      if (!failure) failure = std::current_exception();
    }
  };
  if (resumed < o.trials) {
    std::vector<std::thread> pool;
    for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
    if (failure) std::rethrow_exception(failure);
  }
  progress.finish(std::to_string(resumed) + " resumed");
  write_text_atomic(o.out + "/frames.csv", frames_csv(images));
  int failed_frames = 0;
  for (const auto& t : images)
    for (const auto& f : t->frames) failed_frames += f.status == "ok" ? 0 : 1;

  // 2. The filter on every row, with the images and with simulated measurements of the same trials.
  std::map<std::uint64_t, std::shared_ptr<const TrialImages>> by_seed;
  for (int i = 0; i < o.trials; ++i) by_seed[seeds[static_cast<std::size_t>(i)]] = images[static_cast<std::size_t>(i)];
  nav::SourceFactory from_images = [&](std::uint64_t s) { return ImageLoop::replay(by_seed.at(s), truth, sc); };
  const nav::SourceFactory simulated = simulated_sensor_factory(truth, stars, sc, sensor);
  std::vector<SummaryRow> summary;
  for (const auto& [c, con] : table_rows(o.case_name, o.constraint)) {
    const std::string stem = nav::to_string(c) + "_" + (con ? "on" : "off");
    for (const std::string mode : {"images", "simulated"}) {
      if (mode == "simulated" && !o.simulated) continue;
      nav::MonteCarloResult mc = nav::run_monte_carlo(truth, sc.nav, c, con, o.trials, o.seed,
                                                      mode == "images" ? from_images : simulated, threads);
      std::cerr << "e2e " << mode << " " << stem << ": " << std::setprecision(3) << mc.seconds << " s\n";
      write_series(o.out, mode + "_" + stem, mc);
      summary.push_back({mode, std::move(mc)});
      write_text_atomic(o.out + "/summary.csv", summary_csv(summary));
    }
  }
  write_truth_csv(o.out + "/truth.csv", truth, 10.0);

  // 3. Report.
  const std::string table = summary_table(summary);
  const std::string frames = frame_report(images, sc, truth);
  std::ostringstream report;
  report << "# starfix e2e\n\nScenario `" << sc.path << "`, " << o.trials << " trials, seed " << o.seed << ", "
         << epochs.size() << " frames per trial at " << sc.nav.star_rate_hz << " Hz in " << truth.spec.windows.size()
         << " windows; " << failed_frames
         << " frames gave nothing to the filter (reported in frames.csv, never fused).\n\n"
         << "## Navigation at " << sc.trajectory.end_s << " s (RMSE over trials of the error norm)\n\n"
         << table << "\n![errors](nav_rmse.png)\n\n## Frames\n\n"
         << frames << "\nAnnotated frames (grey: detections, "
         << "green: identified, red: refraction stars):\n\n";
  for (const auto& entry : fs::directory_iterator(png_dir))
    if (entry.path().extension() == ".png") report << "![](frames/" << entry.path().filename().string() << ")\n";
  write_text_atomic(o.out + "/report.md", report.str());
  std::cout << "\n" << table << "\n" << frames << "\n" << plot_nav(o.out) << "; report " << o.out << "/report.md\n";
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
  cmd->add_option("--seed", o->seed, "Seed of the trials")->capture_default_str();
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
