#include "starfix/sim/runs.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <mutex>
#include <sstream>

#include "starfix/core/camera.hpp"
#include "starfix/core/parallel.hpp"
#include "starfix/core/text_file.hpp"
#include "starfix/sim/image_loop.hpp"
#include "starfix/sim/trial_store.hpp"

namespace starfix::sim {
namespace {

namespace fs = std::filesystem;

void say(const RunObserver& o, const std::string& line) {
  if (o.log) o.log(line);
}

std::unique_ptr<ProgressSink> progress_of(const RunObserver& o, const std::string& what, std::size_t total) {
  struct Silent : ProgressSink {
    void step(std::size_t) override {}
    void finish(const std::string&) override {}
  };
  if (o.progress)
    if (auto p = o.progress(what, total)) return p;
  return std::make_unique<Silent>();
}

std::string row_stem(nav::Case c, bool constraint) {
  return nav::to_string(c) + "_" + (constraint ? "on" : "off");
}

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

// Each trial's refraction errors against the truth at the true pose (refraction_errors.csv): which trials carry
// the tails.
std::string refraction_errors_csv(const std::vector<RefractionErrorStats>& per_trial) {
  std::ostringstream os;
  os << "trial,star_frames,mean_sigma,rms_sigma,beyond_3,beyond_5,star_windows,rms_window_z,windows_beyond_3,"
        "max_window_z,rms_window_slope_z\n"
     << std::setprecision(6);
  for (std::size_t i = 0; i < per_trial.size(); ++i) {
    const RefractionErrorStats& r = per_trial[i];
    os << i << ',' << r.stars << ',' << r.mean_normalised << ',' << r.rms_normalised << ',' << r.beyond_3 << ','
       << r.beyond_5 << ',' << r.star_windows << ',' << r.rms_window_z << ',' << r.windows_beyond_3 << ','
       << r.max_window_z << ',' << r.rms_window_slope_z << '\n';
  }
  return os.str();
}

// The scene part in the filter's band (scene_error_stats).
SceneErrorStats scene_stats(const std::vector<RefractionErrorStats>& per_trial, const config::Scenario& sc) {
  return scene_error_stats(per_trial, sc.nav.filter.refraction_min_km * 1e3, sc.nav.filter.refraction_max_km * 1e3);
}

// A star's catalogue direction from its key (1e-4 units), as three CSV columns.
void write_direction(std::ostream& os, const std::array<long, 3>& d) {
  os << static_cast<double>(d[0]) * 1e-4 << ',' << static_cast<double>(d[1]) * 1e-4 << ','
     << static_cast<double>(d[2]) * 1e-4;
}

// Each star-window's error across the trials (scene_refraction.csv): its scene part (the mean over the trials), the
// trials' spread about it, its frames and tangent height.
std::string scene_refraction_csv(const SceneErrorStats& scene) {
  std::ostringstream os;
  os << "window,dir_x,dir_y,dir_z,trials,mean_frames,mean_sigma,spread_sigma,tangent_height_km\n"
     << std::setprecision(6);
  for (const auto& g : scene.star_window_list) {
    os << g.window << ',';
    write_direction(os, g.direction);
    os << ',' << g.trials << ',' << g.mean_frames << ',' << g.mean_e << ',' << g.spread << ','
       << g.tangent_height_m / 1e3 << '\n';
  }
  return os.str();
}

// The same per star-frame (scene_refraction_frames.csv), by truth sample index.
std::string scene_refraction_frames_csv(const SceneErrorStats& scene) {
  std::ostringstream os;
  os << "window,dir_x,dir_y,dir_z,epoch,trials,mean_sigma,spread_sigma,tangent_height_km\n" << std::setprecision(6);
  for (const auto& f : scene.star_frame_list) {
    os << f.window << ',';
    write_direction(os, f.direction);
    os << ',' << f.epoch << ',' << f.trials << ',' << f.mean_e << ',' << f.spread << ',' << f.tangent_height_m / 1e3
       << '\n';
  }
  return os.str();
}

// Frame statistics for the report: what the image pipeline delivered against what the simulator assumes.
std::string frame_report(const std::vector<std::shared_ptr<const TrialImages>>& trials,
                         const std::vector<RefractionErrorStats>& refraction_per_trial, const SceneErrorStats& scene,
                         const config::Scenario& sc) {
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
  RefractionErrorStats refraction;
  for (const auto& t : refraction_per_trial) refraction.add(t);
  os << "\nRefraction stars against the truth at the true pose: " << refraction.stars
     << " star-frames, normalised error RMS " << refraction.rms_normalised << "; over " << refraction.star_windows
     << " star-windows of " << std::setprecision(1) << refraction.mean_frames << " frames on average, RMS of sum(e) / "
     << "sqrt(N) " << std::setprecision(3) << refraction.rms_window_z << " (1 if independent): a common part of "
     << refraction.common_sigma << " sigma per star and window. Mean error " << refraction.mean_normalised
     << " sigma; between two stars of a window, mean product of their window means " << std::setprecision(4)
     << refraction.cross_star << " sigma^2 (0 if each star's common part is its own). Tails: " << refraction.beyond_3
     << " star-frames beyond 3 sigma (" << std::setprecision(3)
     << 100.0 * refraction.beyond_3 / std::max(1, refraction.stars) << " %; Gaussian 0.27 %), " << refraction.beyond_5
     << " beyond 5; " << refraction.windows_beyond_3 << " star-windows with |sum(e) / sqrt(N)| > 3 ("
     << 100.0 * refraction.windows_beyond_3 / std::max(1, refraction.star_windows) << " %), the largest "
     << refraction.max_window_z << ". Trend along a star's frames of a window (its slope over its white sigma): RMS "
     << refraction.rms_window_slope_z << " (1 if none; per trial: refraction_errors.csv).\n\n"
     << "| tangent height (km) | star-frames | mean error (sigma) | RMS (sigma) |\n|---|---|---|---|\n";
  for (int b = 0; b < RefractionErrorStats::kHeightBands; ++b) {
    const double lo = (RefractionErrorStats::kBandLowM + b * RefractionErrorStats::kBandWidthM) / 1e3;
    const double n_b = std::max(1, refraction.band_stars[b]);
    os << std::setprecision(0) << "| " << lo << "-" << lo + RefractionErrorStats::kBandWidthM / 1e3 << " | "
       << refraction.band_stars[b] << " | " << std::setprecision(3) << refraction.band_sum_e[b] / n_b << " | "
       << std::sqrt(refraction.band_sum_e2[b] / n_b) << " |\n";
  }
  if (scene.star_windows > 0) {
    os << "\nAcross the trials (the same scene, other noise; scene_refraction.csv): " << scene.star_windows
       << " star-windows seen in " << std::setprecision(1) << scene.mean_trials << " trials on average; of a "
       << "star-window's mean error, the part common to every trial (the scene's) " << std::setprecision(3)
       << scene.scene_sigma << " sigma RMS, mean " << scene.scene_mean << " sigma; each trial's own common part "
       << scene.trial_sigma << " sigma RMS; per star-frame (scene_refraction_frames.csv) the scene part is "
       << scene.frame_scene_sigma << " sigma RMS over " << scene.star_frames
       << " star-frames: " << scene.frame_scene_sigma_all << " over the " << scene.frames_in_all
       << " that every trial measured, " << scene.frame_scene_sigma_some << " (mean " << scene.frame_mean_some
       << ") over the " << scene.frames_in_some
       << " that only some did (the mean of the trials that kept the star: a selection, not a part all share). The "
       << "scene part's mean over each window's stars:";
    for (const auto& w : scene.windows)
      os << (&w == &scene.windows.front() ? " " : ", ") << "window " << w.window << " " << w.mean_scene << " ("
         << w.stars << " stars)";
    os << ".\n";
  }
  return os.str();
}

}  // namespace

StudySetup prepare_study(config::Scenario scenario, const SensorConfig& sensor, const std::string& catalog_path) {
  StudySetup s{std::move(scenario), sensor, catalog_path, {}, {}};
  const CameraModel camera(sensor.camera);
  s.stars =
      catalogue_directions(catalog_path, Epoch::parse_utc(s.scenario.trajectory.launch_utc), s.scenario.star_mag_limit);
  s.truth = nav::generate_trajectory(s.scenario.trajectory, camera,
                                     refraction_information_score(s.stars, s.scenario, sensor));
  return s;
}

StudyResult run_nav_study(const StudySetup& setup, const NavStudyOptions& o, const RunObserver& observer) {
  const config::Scenario& sc = setup.scenario;
  const std::unique_ptr<WorkQueue> threads = o.queue ? nullptr : make_thread_queue(worker_count(o.threads, o.trials));
  WorkQueue& queue = o.queue ? *o.queue : *threads;
  if (queue.is_root()) fs::create_directories(o.out_dir);
  const nav::SourceFactory factory = simulated_sensor_factory(setup.truth, setup.stars, sc, setup.sensor);
  StudyResult out;
  for (const auto& [c, con] : table_rows(o.case_name, o.constraint)) {
    const std::string stem = row_stem(c, con);
    auto progress = progress_of(observer, "nav " + stem, static_cast<std::size_t>(o.trials));
    nav::NavConfig cfg = sc.nav;
    cfg.linear_twin = o.linear_twin;
    nav::MonteCarloResult mc = nav::run_monte_carlo(setup.truth, cfg, c, con, o.trials, o.seed, factory, queue,
                                                    [&](int done) { progress->step(static_cast<std::size_t>(done)); });
    if (!queue.is_root()) continue;  // the root writes
    std::ostringstream note;
    note << std::setprecision(3) << mc.seconds << " s";
    progress->finish(note.str());
    write_series(o.out_dir, stem, mc);
    out.summary.push_back({"simulated", std::move(mc)});
    // Rewritten after every row, so an interrupted run keeps what it finished.
    write_text_atomic(o.out_dir + "/summary.csv", summary_csv(out.summary));
  }
  if (!queue.is_root()) return out;
  write_truth_csv(o.out_dir + "/truth.csv", setup.truth, 10.0);
  out.table = summary_table(out.summary);
  std::ostringstream report;
  report << "# starfix nav\n\nScenario `" << sc.path << "`, " << o.trials << " trials per row, seed " << o.seed
         << ". RMSE over trials of the error norm at " << sc.trajectory.end_s << " s.\n\n"
         << out.table;
  write_text_atomic(o.out_dir + "/report.md", report.str());
  return out;
}

namespace {

// The image trials of a run: where each is stored, what it depends on, and what is already there.
struct ImageTrials {
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> run_keys, files;
  std::vector<std::shared_ptr<const TrialImages>> images;  // empty where still to render
};

ImageTrials plan_image_trials(const StudySetup& setup, const E2eStudyOptions& o, const std::string& trial_dir) {
  const auto n = static_cast<std::size_t>(o.trials);
  ImageTrials t;
  t.seeds.resize(n);
  t.run_keys.resize(n);
  t.files.resize(n);
  t.images.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    t.seeds[i] = nav::trial_seed(o.seed, i);
    t.run_keys[i] = trial_run_key(setup.scenario, setup.catalog_path, setup.truth, t.seeds[i]);
    std::ostringstream name;
    name << trial_dir << "/trial_" << std::setw(4) << std::setfill('0') << i << ".csv";
    t.files[i] = name.str();
  }
  return t;
}

// Keeps the trial files of this run; counts those of another run (they are rendered again).
void resume_image_trials(ImageTrials& t, E2eStudyResult& out) {
  for (std::size_t i = 0; i < t.files.size(); ++i) {
    bool other_run = false;
    if (auto images = load_trial_images(t.files[i], t.run_keys[i], &other_run)) {
      t.images[i] = std::make_shared<const TrialImages>(std::move(*images));
      ++out.resumed;
    }
    out.stale += other_run ? 1 : 0;
  }
}

}  // namespace

struct ImageResources {
  ImageLoopResources loaded;
  std::string notes;  // what loading them said (a pattern database built, ...), for the observer
};

namespace {
std::shared_ptr<const ImageResources> load_image_resources(const SensorConfig& sensor, const std::string& catalog_path,
                                                           const std::string& pattern_db_path,
                                                           const config::Scenario& scenario) {
  std::ostringstream notes;
  auto r = std::make_shared<ImageResources>();
  r->loaded = load_image_loop_resources(sensor, catalog_path, pattern_db_path, scenario, &notes);
  r->notes = notes.str();
  return r;
}
}  // namespace

PendingImageResources start_image_resources(const SensorConfig& sensor, const std::string& catalog_path,
                                            const std::string& pattern_db_path, const config::Scenario& scenario) {
  return std::async(std::launch::async, load_image_resources, sensor, catalog_path, pattern_db_path, scenario).share();
}

namespace {

// Renders and processes the missing trials on the queue: one catalogue, sky index, pattern database and
// calibration per process, a renderer and pipeline per worker; each trial is saved by the process that ran it, as it
// finishes (a shared folder under MPI). Failed trials are reported and counted; the others go on.
int render_image_trials(ImageTrials& t, const StudySetup& setup, const E2eStudyOptions& o, const std::string& png_dir,
                        WorkQueue& queue, const RunObserver& observer, ProgressSink& progress, std::size_t done) {
  std::vector<int> todo;
  for (std::size_t i = 0; i < t.images.size(); ++i)
    if (!t.images[i]) todo.push_back(static_cast<int>(i));
  if (todo.empty()) return 0;
  const std::shared_ptr<const ImageResources> resources =
      o.resources.valid() ? o.resources.get()
                          : load_image_resources(setup.sensor, setup.catalog_path, o.pattern_db_path, setup.scenario);
  const ImageLoopResources& shared = resources->loaded;
  std::istringstream lines(resources->notes);
  for (std::string line; std::getline(lines, line);) say(observer, line);
  std::vector<std::unique_ptr<ImageLoop>> loops(static_cast<std::size_t>(queue.workers()));
  int failed = 0;
  queue.run(
      static_cast<int>(todo.size()),
      [&](int worker, int item) {
        auto& loop = loops[static_cast<std::size_t>(worker)];
        if (!loop) loop = std::make_unique<ImageLoop>(setup.sensor, shared, setup.truth, setup.scenario);
        const auto i = static_cast<std::size_t>(todo[static_cast<std::size_t>(item)]);
        const TrialImages images =
            loop->run(static_cast<int>(i), t.seeds[i], static_cast<int>(i) < o.png_trials ? png_dir : std::string());
        save_trial_images(t.files[i], images, t.run_keys[i]);
        return std::string();  // the trial file is the result: the root reads it
      },
      [&](int, std::string) { progress.step(++done); },
      [&](int item, const std::string& message) {
        say(observer, "e2e: trial " + std::to_string(todo[static_cast<std::size_t>(item)]) + " failed on " + message);
        ++failed;
      });
  return failed;
}

// The images of trial i: in memory, or from its file (written by whichever process ran it).
std::shared_ptr<const TrialImages> trial_images(const ImageTrials& t, std::size_t i) {
  if (t.images[i]) return t.images[i];
  auto images = load_trial_images(t.files[i], t.run_keys[i]);
  if (!images) throw std::runtime_error(t.files[i] + ": trial images missing or of another run");
  return std::make_shared<const TrialImages>(std::move(*images));
}

// The filter on every row, with the images and with simulated measurements of the same trials.
void run_filter_rows(const ImageTrials& t, const StudySetup& setup, const E2eStudyOptions& o,
                     const RunObserver& observer, E2eStudyResult& out) {
  const config::Scenario& sc = setup.scenario;
  std::map<std::uint64_t, std::size_t> by_seed;
  for (std::size_t i = 0; i < t.seeds.size(); ++i) by_seed[t.seeds[i]] = i;
  // replay_without_scene: every trial's refraction errors are needed first (each rank reads them).
  std::shared_ptr<const SceneOffsets> scene;
  if (sc.replay_without_scene) {
    std::vector<RefractionErrorStats> per_trial;
    for (std::size_t i = 0; i < t.seeds.size(); ++i)
      per_trial.push_back(refraction_error_stats(*trial_images(t, i), setup.truth, *RefractionTable::us76()));
    scene = std::make_shared<const SceneOffsets>(scene_offsets(scene_stats(per_trial, sc)));
  }
  nav::SourceFactory from_images = [&](std::uint64_t s) {
    return ImageLoop::replay(trial_images(t, by_seed.at(s)), setup.truth, sc, scene);
  };
  const nav::SourceFactory simulated = simulated_sensor_factory(setup.truth, setup.stars, sc, setup.sensor);
  std::vector<nav::MonteCarloRow> rows;
  std::vector<std::pair<std::string, std::string>> labels;  // mode, row stem
  for (const auto& [c, con] : table_rows(o.case_name, o.constraint))
    for (const std::string mode : {"images", "simulated"}) {
      if (mode == "simulated" && !o.simulated) continue;
      rows.push_back({sc.nav, c, con, mode == "images" ? from_images : simulated});
      labels.emplace_back(mode, row_stem(c, con));
    }
  // Every row's trials on one queue: a run of few trials fills the threads that one row's trials would leave idle.
  const std::unique_ptr<WorkQueue> threads =
      o.queue ? nullptr : make_thread_queue(worker_count(o.threads, static_cast<int>(rows.size()) * o.trials));
  WorkQueue& queue = o.queue ? *o.queue : *threads;
  std::vector<nav::MonteCarloResult> results = nav::run_monte_carlo_rows(setup.truth, rows, o.trials, o.seed, queue);
  if (!queue.is_root()) return;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& [mode, stem] = labels[r];
    std::ostringstream note;
    note << "e2e " << mode << " " << stem << ": " << std::setprecision(3) << results[r].seconds << " s";
    say(observer, note.str());
    write_series(o.out_dir, mode + "_" + stem, results[r]);
    out.summary.push_back({mode, std::move(results[r])});
  }
  write_text_atomic(o.out_dir + "/summary.csv", summary_csv(out.summary));
}

std::string e2e_report(const StudySetup& setup, const E2eStudyOptions& o, const E2eStudyResult& out,
                       std::size_t frames_per_trial, const std::string& png_dir) {
  const config::Scenario& sc = setup.scenario;
  std::ostringstream report;
  report << "# starfix e2e\n\nScenario `" << sc.path << "`, " << o.trials << " trials, seed " << o.seed << ", "
         << frames_per_trial << " frames per trial at " << sc.nav.star_rate_hz << " Hz in "
         << setup.truth.spec.windows.size() << " windows; " << out.failed_frames
         << " frames gave nothing to the filter (reported in frames.csv, never fused).\n\n";
  if (sc.replay_simulated != "none")
    report << "The `images` rows are a diagnostic (`star_sensor.images.replay_simulated: " << sc.replay_simulated
           << "`): the simulator's errors in place of the images' on their "
           << (sc.replay_simulated == "refraction" ? "refraction stars" : "attitudes") << ".\n\n";
  if (sc.replay_without_scene)
    report << "The `images` rows are a diagnostic (`star_sensor.images.replay_without_scene: true`): each refraction "
              "star's error less its scene part, the mean over this run's trials of that star at that epoch.\n\n";
  report << "## Navigation at " << sc.trajectory.end_s << " s (RMSE over trials of the error norm)\n\n"
         << out.table << "\n![errors](nav_rmse.png)\n\n## Frames\n\n"
         << out.frames_report << "\nAnnotated frames (grey: detections, "
         << "green: identified, red: refraction stars):\n\n";
  std::vector<std::string> pngs;
  for (const auto& entry : fs::directory_iterator(png_dir))
    if (entry.path().extension() == ".png") pngs.push_back(entry.path().filename().string());
  std::sort(pngs.begin(), pngs.end());
  for (const auto& name : pngs) report << "![](frames/" << name << ")\n";
  return report.str();
}

}  // namespace

E2eStudyResult run_e2e_study(const StudySetup& setup, const E2eStudyOptions& o, const RunObserver& observer) {
  const std::unique_ptr<WorkQueue> threads = o.queue ? nullptr : make_thread_queue(worker_count(o.threads, o.trials));
  WorkQueue& queue = o.queue ? *o.queue : *threads;
  const auto epochs = star_epochs(setup.truth, setup.scenario.nav.star_rate_hz);
  const std::string trial_dir = o.out_dir + "/trials", png_dir = o.out_dir + "/frames";
  fs::create_directories(trial_dir);  // every process: the folder may be shared, or each machine's own
  fs::create_directories(png_dir);
  E2eStudyResult out;

  // 1. Images: render and process every epoch of every trial (resumable, one file per trial).
  ImageTrials trials = plan_image_trials(setup, o, trial_dir);
  if (o.resume) resume_image_trials(trials, out);
  if (out.stale > 0)
    say(observer, "e2e: " + std::to_string(out.stale) +
                      " trial files of another run (sensor, poses, calibration or seed differ) are rendered again");
  auto progress = progress_of(observer, "e2e images (" + std::to_string(epochs.size()) + " frames per trial)",
                              trials.images.size());
  progress->resumed(static_cast<std::size_t>(out.resumed));
  const int failed =
      render_image_trials(trials, setup, o, png_dir, queue, observer, *progress, static_cast<std::size_t>(out.resumed));
  progress->finish(std::to_string(out.resumed) + " resumed");
  // Every process decides alike from the files: a trial that failed anywhere left none.
  int missing = 0;
  for (std::size_t i = 0; i < trials.files.size(); ++i)
    missing += trials.images[i] || fs::is_regular_file(trials.files[i]) ? 0 : 1;
  if (failed > 0 || missing > 0)
    throw FailedTrials(std::to_string(std::max(failed, missing)) + " of " + std::to_string(o.trials) +
                       " image trials failed (reported above); the others are saved in " + trial_dir +
                       ": run the same command with --resume to complete the set");
  if (queue.is_root()) {
    for (std::size_t i = 0; i < trials.images.size(); ++i) trials.images[i] = trial_images(trials, i);
    write_text_atomic(o.out_dir + "/frames.csv", frames_csv(trials.images));
    for (const auto& t : trials.images)
      for (const auto& f : t->frames) out.failed_frames += f.status == "ok" ? 0 : 1;
  }

  // 2. The filter on every row.
  run_filter_rows(trials, setup, o, observer, out);
  if (!queue.is_root()) return out;
  write_truth_csv(o.out_dir + "/truth.csv", setup.truth, 10.0);

  // 3. Report.
  out.table = summary_table(out.summary);
  const RefractionTable& atmosphere = *RefractionTable::us76();
  std::vector<RefractionErrorStats> refraction;
  for (const auto& t : trials.images) refraction.push_back(refraction_error_stats(*t, setup.truth, atmosphere));
  write_text_atomic(o.out_dir + "/refraction_errors.csv", refraction_errors_csv(refraction));
  const SceneErrorStats scene = scene_stats(refraction, setup.scenario);
  write_text_atomic(o.out_dir + "/scene_refraction.csv", scene_refraction_csv(scene));
  write_text_atomic(o.out_dir + "/scene_refraction_frames.csv", scene_refraction_frames_csv(scene));
  out.frames_report = frame_report(trials.images, refraction, scene, setup.scenario);
  write_text_atomic(o.out_dir + "/report.md", e2e_report(setup, o, out, epochs.size(), png_dir));
  return out;
}

}  // namespace starfix::sim
