#pragma once
// Images in the loop of the navigator (`starfix e2e`): for one trial, every star-sensor epoch of the scenario's
// windows is rendered at the true pose (OSMesa, refraction, Earth limb, noise, aberration) and processed
// (detection, centroiding, tracking with a lost-in-space fallback, attitude with covariance, refraction stars);
// the results become the navigator's StarEpochs. The frames do not depend on the filter, so one trial's images
// serve every case.
#include <array>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "starfix/config/scenario.hpp"
#include "starfix/nav/navigator.hpp"
#include "starfix/pipeline/attitude_pipeline.hpp"
#include "starfix/render/frame_renderer.hpp"

namespace starfix::sim {

struct FrameRecord {
  int trial = 0;
  int window = 0;
  double t_s = 0.0;
  std::string status;  // ok, or why the frame gave nothing to the filter
  std::string mode;    // lis or track
  int n_detected = 0, n_matched = 0, n_refraction = 0;
  Vec3 error_arcsec = Vec3::Zero();  // attitude error in the sensor frame (starid convention), x, y, roll
  Vec3 sigma_arcsec = Vec3::Zero();  // reported
  double render_ms = 0.0, process_ms = 0.0;
};

struct TrialImages {
  std::map<std::size_t, std::optional<nav::StarEpoch>> epochs;  // by truth sample index
  std::vector<FrameRecord> frames;
};

// The truth sample indices of the star-sensor epochs (as nav::run_trial visits them).
std::vector<std::pair<std::size_t, int>> star_epochs(const nav::Trajectory& truth, double star_rate_hz);

// What every worker's loop reads and none writes: the pipeline's catalogue, sky index and pattern database, and the
// detector calibration the sensor takes before the flight (scenario star_sensor.images.calibration_*; none if 0, or
// if each trial takes its own: calibration_per_trial).
struct ImageLoopResources {
  pipeline::PipelineResources pipeline;
  std::shared_ptr<const starid::DetectorCalibration> calibration;
};
// The seed of a trial's own darks and flats (star_sensor.images.calibration_per_trial): from the scenario's
// calibration_seed and the trial's seed, whichever worker or process runs the trial.
std::uint64_t trial_calibration_seed(const config::Scenario& scenario, std::uint64_t trial_seed);
ImageLoopResources load_image_loop_resources(const SensorConfig& sensor, const std::string& catalog_path,
                                             const std::string& pattern_db_path, const config::Scenario& scenario,
                                             std::ostream* log = nullptr);

// Each star-frame's scene part (sigma) by (window, catalogue direction in 1e-4 units, truth sample index): what
// ImageLoop::replay subtracts with replay_without_scene (scene_offsets, below).
using SceneOffsets = std::map<std::tuple<int, std::array<long, 3>, std::size_t>, double>;

// One worker's loop: its own renderer (a GL context) and pipeline (scratch images) over the shared resources.
class ImageLoop {
 public:
  ImageLoop(const SensorConfig& sensor, const ImageLoopResources& resources, const nav::Trajectory& truth,
            const config::Scenario& scenario);
  // png_dir non-empty: writes an annotated PNG of the first frame of every window there.
  TrialImages run(int trial, std::uint64_t trial_seed, const std::string& png_dir = "");
  // A source for nav::run_trial that replays a trial's epochs, each frame's attitude covariance increased by the
  // scenario's window-common error (star_sensor.images.correlated_*); with star_sensor.images.replay_simulated, the
  // simulator's errors on one measurement. It refers to truth, which must outlive it.
  // scene: each refraction star-frame's scene part (SceneOffsets), subtracted from its error when given
  // (star_sensor.images.replay_without_scene).
  static nav::StarSensorSource replay(std::shared_ptr<const TrialImages> images, const nav::Trajectory& truth,
                                      const config::Scenario& sc, std::shared_ptr<const SceneOffsets> scene = nullptr);

 private:
  const nav::Trajectory& truth_;
  const config::Scenario& scenario_;
  SensorConfig sensor_;
  ImageLoopResources resources_;  // held: the renderer refers to its sky index
  std::unique_ptr<render::FrameRenderer> renderer_;
  std::unique_ptr<pipeline::AttitudePipeline> pipeline_;
};

// The refraction stars a trial's images delivered, against the truth at the true pose: each error normalised by
// its reported centroid sigma, and per star and window z = sum(e) / sqrt(N) over its N frames. Independent errors
// give RMS(z) = 1; a part c (in sigmas) common to a star's frames gives RMS(z)^2 = 1 + (N - 1) c^2.
struct RefractionErrorStats {
  int stars = 0;                 // star-frames measured
  int star_windows = 0;          // stars followed through >= 10 frames of a window
  double rms_normalised = 0.0;   // per frame
  double rms_window_z = 0.0;     // over the star-windows
  double mean_frames = 0.0;      // N per star-window
  double common_sigma = 0.0;     // c implied by the two
  double mean_normalised = 0.0;  // per frame: a bias shared by all stars
  // Between two stars of the same window, the mean product of their window-mean errors (in sigma^2): 0 when each
  // star's common part is its own, c'^2 when a part c' is common to all the window's stars.
  double cross_star = 0.0;
  // The tails, which the RMS figures hide: star-frames beyond 3 and 5 sigma (Gaussian: 0.27 % and 5.7e-7 of
  // them), star-windows whose sum(e) / sqrt(N) is beyond 3, and the largest such |z|.
  int beyond_3 = 0, beyond_5 = 0, windows_beyond_3 = 0;
  double max_window_z = 0.0;
  // By tangent height, 5-km bands from 20 km: a bias that changes as a star sinks through the glow is no window
  // constant, and its trend along the track is what the velocity sees.
  static constexpr int kHeightBands = 6;
  static constexpr double kBandLowM = 20e3, kBandWidthM = 5e3;
  std::array<int, kHeightBands> band_stars{};
  std::array<double, kHeightBands> band_sum_e{}, band_sum_e2{};
  // A trend along each star's frames of a window, which neither the window mean nor the bands see and the velocity
  // does (it reads the rate of R): per star-window the least-squares slope of e over time, normalised by its white
  // sigma, z_s = sum(e (t - t_mean)) / sqrt(sum((t - t_mean)^2)). White errors give RMS(z_s) = 1, whatever part of
  // them is common to the window (it cancels).
  double rms_window_slope_z = 0.0;
  void add(const RefractionErrorStats& o);  // pools another trial's
  // sums for pooling
  double sum_e = 0.0, sum_e2 = 0.0, sum_z2 = 0.0, sum_n = 0.0, sum_pairs = 0.0, pairs = 0.0, sum_slope_z2 = 0.0;
  // This trial's star-windows (>= 10 frames), each with its mean error: for scene_error_stats, not pooled by add().
  struct StarWindowMean {
    int window = -1;
    std::array<long, 3> direction{};  // the catalogue direction, 1e-4 units (the grouping key)
    double mean_e = 0.0;              // sigma
    int frames = 0;
    double tangent_height_m = 0.0;  // mean over the frames
  };
  std::vector<StarWindowMean> star_window_means;
  // This trial's star-frames of those star-windows (the same key) and their errors, for scene_error_stats.
  struct StarFrameError {
    int window = -1;
    std::array<long, 3> direction{};
    std::size_t epoch = 0;  // truth sample index
    double e = 0.0;         // sigma
    double tangent_height_m = 0.0;
  };
  std::vector<StarFrameError> star_frame_errors;
};
RefractionErrorStats refraction_error_stats(const TrialImages& images, const nav::Trajectory& truth,
                                            const RefractionTable& atmosphere);

// What the trials of a run share. Every trial images the same scene (the true trajectory and attitude, the same stars
// at the same pixel phases on the same glow) with other noise, so the part of a star-window's mean error that comes
// from the scene is common to all trials, and the filter, which sees one trial, cannot tell it from the truth. Per
// star-window seen in T >= 2 trials with means m_t: M = mean m_t and the spread V (sample variance over t); M^2 - V / T
// estimates the square of its scene part, and V - mean(1 / N_t) the square of each trial's own common part beyond
// the white noise (N_t frames). m_t is the mean over the star-window's frames in the filter's band [min_height_m,
// max_height_m] (what the filter fuses; below it a few stars, blended or misidentified in some trials, are tens of
// sigma off and would be all of an RMS, also when their window's mean height is in the band), pooled as RMS over the
// star-windows; per window, the mean over its stars of M (a part shared by all of them in every trial, what the
// filter's position follows). The lists for the CSV files hold every height (star_window_list: the means over all
// of a star-window's frames).
struct SceneErrorStats {
  int star_windows = 0;      // with frames in the band in >= 2 trials
  double mean_trials = 0.0;  // T on average
  double scene_sigma = 0.0;  // RMS scene part per star-window (sigma; 0 where the estimate is negative)
  double trial_sigma = 0.0;  // RMS of each trial's own common part per star-window
  double scene_mean = 0.0;   // the scene parts' mean over all star-windows (sigma)
  // The same per star-frame (M, V over the trials of each star at each epoch): a scene part that changes along a
  // star's frames (its pixel phase, its height in the glow) shows here beyond the star-window's.
  int star_frames = 0;             // seen in >= 2 trials
  double frame_scene_sigma = 0.0;  // RMS scene part per star-frame (sigma)
  // Split by whether every trial measured the star-frame: a star that only some trials keep has the mean of the
  // trials whose noise kept it, a selection, not a part of the scene they all share.
  int frames_in_all = 0, frames_in_some = 0;
  double frame_scene_sigma_all = 0.0, frame_scene_sigma_some = 0.0;
  double frame_mean_some = 0.0;  // the mean of M over those only some trials measured (sigma)
  struct Window {
    int window = -1;
    int stars = 0;            // star-windows of it seen in >= 2 trials
    double mean_scene = 0.0;  // the mean of their M (sigma)
  };
  std::vector<Window> windows;
  struct StarWindow {  // for scene_refraction.csv
    int window = -1;
    std::array<long, 3> direction{};
    int trials = 0;
    double mean_frames = 0.0, mean_e = 0.0, spread = 0.0, tangent_height_m = 0.0;
  };
  std::vector<StarWindow> star_window_list;
  struct StarFrame {  // for scene_refraction_frames.csv
    int window = -1;
    std::array<long, 3> direction{};
    std::size_t epoch = 0;
    int trials = 0;
    double mean_e = 0.0, spread = 0.0, tangent_height_m = 0.0;
  };
  std::vector<StarFrame> star_frame_list;
};
SceneErrorStats scene_error_stats(const std::vector<RefractionErrorStats>& per_trial, double min_height_m,
                                  double max_height_m);
// SceneOffsets from SceneErrorStats::star_frame_list.
SceneOffsets scene_offsets(const SceneErrorStats& scene);

}  // namespace starfix::sim
