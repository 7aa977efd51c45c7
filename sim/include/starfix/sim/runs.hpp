#pragma once
// The two Monte Carlo studies as library calls: `nav` (the filter with simulated star-sensor measurements) and
// `e2e` (every star-sensor frame rendered and processed, then the filter on the images and, beside it, on simulated
// measurements of the same trials). Each writes its result folder (summary.csv, time series, NEES, truth.csv,
// report.md; e2e also trials/, frames/ and frames.csv) and returns the summary; the caller only reports.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "starfix/config/scenario.hpp"
#include "starfix/core/sensor_config.hpp"
#include "starfix/core/work_queue.hpp"
#include "starfix/sim/monte_carlo.hpp"

namespace starfix::sim {

// Progress of one stage of a run (the command draws it on the terminal).
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  virtual void step(std::size_t done) = 0;
  virtual void finish(const std::string& summary) = 0;
  // n of the steps were done by an earlier run (resumed): a rate and a time left count from here.
  virtual void resumed(std::size_t /*n*/) {}
};

// How a run reports while it works; every member may be left empty.
struct RunObserver {
  std::function<void(const std::string& line)> log;  // one line of news
  std::function<std::unique_ptr<ProgressSink>(const std::string& what, std::size_t total)> progress;
};

// What both studies share: the scenario's truth and the catalogue stars its simulated sensor sees.
struct StudySetup {
  config::Scenario scenario;  // scenario.sensor_file names the sensor file (the command fills in its default)
  SensorConfig sensor;
  std::string catalog_path;
  CatalogueDirections stars;
  nav::Trajectory truth;
};
// Reads the catalogue's stars to the scenario's depth and solves the trajectory (windows pointed by
// refraction_information_score).
StudySetup prepare_study(config::Scenario scenario, const SensorConfig& sensor, const std::string& catalog_path);

struct StudyOptions {
  std::string out_dir = "nav";
  std::string case_name = "all";    // sins, cns, rcns or all
  std::string constraint = "both";  // on, off or both
  int trials = 100;
  int threads = 0;  // 0: all cores
  std::uint64_t seed = 1;
  // Where the trials run (an MPI job's ranks): every process of the job calls the study, the root writes the
  // outputs. nullptr: this process's `threads`.
  WorkQueue* queue = nullptr;
};

struct NavStudyOptions : StudyOptions {
  bool linear_twin = false;
};

struct StudyResult {
  std::vector<SummaryRow> summary;
  std::string table;  // summary_table(summary)
};

// starfix nav: every row of the table with the scenario's simulated sensor.
StudyResult run_nav_study(const StudySetup& setup, const NavStudyOptions& o, const RunObserver& observer = {});

// The images' catalogue, sky index, pattern database and detector calibration (the darks and flats) for an e2e
// study: none depends on the trajectory, so a command can start loading them on a thread of their own
// (start_image_resources) and solve the trajectory meanwhile. The same sensor, catalogue, pattern database and
// scenario as the study's; a study that finds every trial resumed does not use them.
struct ImageResources;
using PendingImageResources = std::shared_future<std::shared_ptr<const ImageResources>>;
PendingImageResources start_image_resources(const SensorConfig& sensor, const std::string& catalog_path,
                                            const std::string& pattern_db_path, const config::Scenario& scenario);

struct E2eStudyOptions : StudyOptions {
  std::string pattern_db_path;      // empty: beside the catalogue
  int png_trials = 1;               // trials whose first frame per window is saved annotated in OUT/frames
  bool resume = false;              // keep the trials of this run already in OUT/trials
  bool simulated = true;            // also the rows with simulated measurements of the same trials
  PendingImageResources resources;  // started by start_image_resources; none: loaded when the first trial needs them
};

struct E2eStudyResult : StudyResult {
  std::string frames_report;  // what the image pipeline delivered against what the simulator assumes
  int resumed = 0, stale = 0, failed_frames = 0;
};
// Thrown by run_e2e_study when image trials failed (each was reported to the observer as it failed, with the rank
// and host that ran it): the other trials are saved, `--resume` runs the missing ones.
struct FailedTrials : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// starfix e2e: images of every trial (resumable, one file per trial), then the filter on every row.
E2eStudyResult run_e2e_study(const StudySetup& setup, const E2eStudyOptions& o, const RunObserver& observer = {});

}  // namespace starfix::sim
