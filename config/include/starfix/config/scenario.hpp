#pragma once
// The navigation scenario file (assets/scenarios/default.yaml): trajectory and windows, IMU errors, the calibrated
// initial errors, the filter and the star sensor (simulated-measurement model and, for images, the sensor file).
#include <cstdint>
#include <string>
#include <vector>

#include "starfix/nav/navigator.hpp"
#include "starfix/nav/simulated_sensor.hpp"
#include "starfix/nav/trajectory.hpp"

namespace starfix::config {

struct Scenario {
  std::string path;
  nav::TrajectorySpec trajectory;
  nav::NavConfig nav;
  nav::SimulatedSensorConfig simulated;
  std::string sensor_file;      // star sensor description (empty: the command's default sensor)
  double star_mag_limit = 6.5;  // catalogue stars the simulated sensor considers
  // Images: the part of the attitude error common to a window's frames (the same stars on the same pixels' fixed
  // patterns), measured in docs/e2e.md. Each frame's covariance gains N times it (N frames
  // per window), so that N fused frames weigh as their mean with its common error.
  bool refraction_noise_crlb = true;  // simulated refraction noise: the sensor's CRLB per star, or the constant
  double correlated_cross_arcsec = 0.0;
  double correlated_roll_arcsec = 0.0;
  // Images: the part of each refraction star's centroid error common to its frames in a window, in units of its
  // sigma (the limb glow and the calibration residual under it do not change); each frame's sigma^2 gains N c^2.
  double correlated_refraction_fraction = 0.0;
  // Images: dark and flat frames the sensor takes before the flight (0 darks: frames are processed uncalibrated).
  int calibration_darks = 0;
  int calibration_flats = 0;
  // Images: the seed of the calibration frames' temporal noise. One calibration serves every trial of a run, so its
  // residual is an error the trials share (docs/e2e.md): another seed draws another.
  std::uint64_t calibration_seed = 1;
  // Images: each trial takes its own darks and flats (seeded by calibration_seed and the trial's seed), so that the
  // calibration's residual is drawn per trial as the simulator draws its errors, not shared by every trial of a run.
  bool calibration_per_trial = false;
  // Images: a draw of the frames' noise apart from the trial's seed (0: the trial's own). The same trials (truth,
  // IMU, initial errors, simulated rows) with other frames: how much one table's image rows owe to their draw.
  std::uint64_t noise_seed = 0;
  // Images: how the stars are drawn (render::make_rasterizer): auto, egl, osmesa or cpu.
  std::string rasterizer = "auto";
  // Images: the centroider of the image pipeline (starid::make_centroider's names).
  std::string centroid = "gauss";
  // Images, a diagnostic of the replay: "refraction" puts the simulator's errors in place of the images' on their
  // refraction stars (the same stars and sigmas), "attitude" on their attitudes (the same covariance), "none" keeps
  // what the images measured. Which of the images' measurements sets the navigation (docs/e2e.md).
  std::string replay_simulated = "none";
  // Images, a diagnostic of the replay: each refraction star's error less its scene part, the mean over the run's
  // trials of that star at that epoch (sim::scene_error_stats): what no trial's noise drew removed (docs/e2e.md).
  bool replay_without_scene = false;
};

// Loads a scenario file with "--set a.b=value" overrides; unknown keys and values out
// of range are errors naming the file, line and key.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});

// Star-sensor frames in a window at star_rate_hz, both ends included (10 s at 10 Hz: 101).
double frames_per_window(const nav::ObservationWindow& w, double star_rate_hz);

}  // namespace starfix::config
