#pragma once
// One image trial's results on disk (an e2e run's OUT/trials/trial_NNNN.csv), so that an interrupted run resumes.
#include <cstdint>
#include <optional>
#include <string>

#include "starfix/config/scenario.hpp"
#include "starfix/sim/image_loop.hpp"

namespace starfix::sim {

// Trial results on disk, so an interrupted run resumes: one CSV per trial with its epochs and frame records, and
// the key of the run that made it (sc.sensor_file must name the sensor file). load: empty when missing, incomplete, or
// of another run (*stale set).
void save_trial_images(const std::string& path, const TrialImages& t, const std::string& run_key);
std::optional<TrialImages> load_trial_images(const std::string& path, const std::string& run_key,
                                             bool* stale = nullptr);
// What a trial's images depend on, hashed: the sensor file, the catalogue file, the true pose of every frame, the
// catalogue depth, the calibration frames and the trial seed. --resume never mixes in trials of another run, and a
// change of filter settings re-runs only the filter.
std::string trial_run_key(const config::Scenario& sc, const std::string& catalog_path, const nav::Trajectory& truth,
                          std::uint64_t trial_seed);

}  // namespace starfix::sim
