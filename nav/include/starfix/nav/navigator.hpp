#pragma once
// One navigation trial: SINS from a perturbed initial state on simulated IMU data, the 15-state information filter
// fed by the virtual accelerometer constraint (free flight), star-sensor attitude and refraction apparent heights,
// error-state feedback; and the Monte Carlo over trials in parallel threads.
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "starfix/core/atmosphere.hpp"
#include "starfix/core/work_queue.hpp"
#include "starfix/nav/error_model.hpp"
#include "starfix/nav/imu.hpp"
#include "starfix/nav/refraction_height.hpp"
#include "starfix/nav/trajectory.hpp"

namespace starfix::nav {

enum class Case { sins, cns, rcns };
std::string to_string(Case c);
Case case_from_string(const std::string& s);  // throws std::invalid_argument naming the text

struct InitialErrors {  // 1 sigma per axis, inertial axes
  double position_m = 100.0;
  double velocity_mps = 0.1;
  double attitude_arcsec = 30.0;
};

struct FilterConfig {
  double step_s = 0.1;                     // prediction step (a multiple of the IMU interval)
  double constraint_interval_s = 1.0;      // the virtual observation averages the accelerometer over this
  double constraint_extra_sigma_ug = 0.0;  // added to its noise (unmodelled specific force in free flight)
  double gate_probability = 0.9999;        // chi-square gate; <= 0 disables it
  double refraction_min_km = 20.0;         // refraction stars fused when the model's h_g is in this band
  double refraction_max_km = 50.0;
  double refraction_model_sigma_m = 100.0;  // the fitted atmosphere's error in h_a (the paper's density error)
  double output_interval_s = 1.0;           // time series sampling
  bool raytraced_refraction_model = false;  // diagnostic: the estimator uses the truth atmosphere
  bool refraction_bias_state = true;        // estimate a common bias of the model's apparent heights
  double refraction_bias_sigma_m = 150.0;   // its prior 1 sigma
};

// One star-sensor epoch as the filter receives it. The attitude error convention: C~_i_s = C_i_s exp([d x]),
// d ~ N(0, cov_s) resolved in the sensor frame.
struct StarEpoch {
  bool attitude_valid = false;
  Quat q_i_s = Quat::Identity();
  Mat3 cov_s = Mat3::Identity();
  std::vector<RefractionObservation> refraction;
};

// Called at every star-sensor epoch inside a window with the truth (for simulators and renderers; the filter never
// sees it) and the SINS solution predicted to the epoch (to seed tracking). Empty: no usable frame.
using StarSensorSource =
    std::function<std::optional<StarEpoch>(const TruthSample& truth, const NavSolution& predicted, std::size_t window)>;

struct NavConfig {
  ImuErrorModel imu;
  InitialErrors initial;
  FilterConfig filter;
  double star_rate_hz = 5.0;  // star-sensor epochs inside the windows
  bool linear_twin = false;   // run the consistent-by-construction reference beside each trial (linear_twin.hpp)
};

struct SourceCounts {
  int fused = 0, rejected = 0;
};

struct TrialResult {
  std::vector<double> t;
  std::vector<StateVec> error;          // estimate - truth at the output epochs
  std::vector<StateVec> sigma;          // filter 1 sigma
  std::vector<double> nees_window_end;  // NEES (the 15 states with a truth) at each window's end, then at the end
  std::vector<std::uint32_t> outside_3sigma_window_end;  // at the window ends, bit j set: component j exceeds 3 sigma
  std::vector<std::uint32_t> twin_outside_3sigma_window_end;  // the same for the linear twin (if run)
  double twin_nees_final = 0.0;
  // With the twin: the probability that an exactly consistent filter passes every window-end check on this trial's
  // measurements (linear_twin.hpp), NaN without it.
  double expected_consistent = std::numeric_limits<double>::quiet_NaN();
  SourceCounts constraint, attitude, refraction;
  int frames_failed = 0;
  double nees_final = 0.0;
  StateVec error_final = StateVec::Zero();
};

// How many of a window's n epochs t_j = t0 + j / rate_hz see a star whose tangent height is h_m now (t_s) and moves
// at h_rate_mps inside [lo_m, hi_m]: the frames of it the filter will fuse. At least 1 (the present one). A star with
// an error part c sigma common to M frames weighs as their mean when each frame's variance is (1 + M c^2) sigma^2.
int frames_in_band(double h_m, double h_rate_mps, double t_s, double t0_s, double rate_hz, int n, double lo_m,
                   double hi_m);

TrialResult run_trial(const Trajectory& truth, const NavConfig& cfg, Case c, bool constraint, std::uint64_t seed,
                      const StarSensorSource& source);

// Monte Carlo: trials seeded from (seed, trial index), run on `threads` threads; sources made per trial.
using SourceFactory = std::function<StarSensorSource(std::uint64_t trial_seed)>;

struct MonteCarloResult {
  Case c = Case::sins;
  bool constraint = false;
  int trials = 0;
  std::vector<double> t;
  std::vector<double> pos_rmse_m, vel_rmse_mps, att_rmse_rad;        // RMS over trials of the error norm
  std::vector<double> pos_sigma3_m, vel_sigma3_mps, att_sigma3_rad;  // mean over trials of 3 sqrt(trace)
  std::vector<double> nees_final;                                    // per trial
  std::vector<StateVec> error_final, sigma_final;                    // per trial, at the last output epoch
  std::vector<TrialResult> examples;                                 // the first trial's full series
  double consistent_fraction = 0.0;        // trials with every component within 3 sigma at every window end
  double component_within_fraction = 0.0;  // of all (trial, window end, component) checks
  int checks_per_trial = 0;
  std::array<int, kNavStates> trials_outside_by_component{};  // trials with component j outside 3 sigma at least once
  // The linear twin's (NaN when not run): its share of trials with every check within 3 sigma, and its mean NEES.
  double twin_consistent_fraction = std::numeric_limits<double>::quiet_NaN();
  double twin_nees_mean = std::numeric_limits<double>::quiet_NaN();
  // The mean of the trials' expected_consistent (NaN when not run).
  double expected_consistent_fraction = std::numeric_limits<double>::quiet_NaN();
  SourceCounts constraint_counts, attitude_counts, refraction_counts;
  int frames_failed = 0;
  double seconds = 0.0;
};

MonteCarloResult run_monte_carlo(const Trajectory& truth, const NavConfig& cfg, Case c, bool constraint, int trials,
                                 std::uint64_t seed, const SourceFactory& factory, int threads,
                                 const std::function<void(int done)>& progress = {});
// The same on a work queue (an MPI job's processes): every process calls it; the root's result is the run's (the
// same, digit for digit, as on threads: trials are folded in trial order), the others' is empty. A trial that
// throws stops the run with that error, on the root, after the rest have finished.
MonteCarloResult run_monte_carlo(const Trajectory& truth, const NavConfig& cfg, Case c, bool constraint, int trials,
                                 std::uint64_t seed, const SourceFactory& factory, WorkQueue& queue,
                                 const std::function<void(int done)>& progress = {});

// One row of a table: a filter and the measurements it fuses.
struct MonteCarloRow {
  NavConfig cfg;
  Case c = Case::sins;
  bool constraint = false;
  SourceFactory factory;
};
// Several rows' trials on one queue (rows x trials items), so that a few trials of several rows fill the workers one
// row's would leave idle. Each row's result is run_monte_carlo's for it, digit for digit (the same seeds, folded in
// trial order); its seconds count from the start to its last trial. progress(done) counts every row's trials.
std::vector<MonteCarloResult> run_monte_carlo_rows(const Trajectory& truth, const std::vector<MonteCarloRow>& rows,
                                                   int trials, std::uint64_t seed, WorkQueue& queue,
                                                   const std::function<void(int done)>& progress = {});

// A trial's result as bytes and back (what a process sends the root), bit for bit.
std::string encode_trial(const TrialResult& r);
TrialResult decode_trial(std::string_view bytes);

std::uint64_t trial_seed(std::uint64_t seed, std::uint64_t trial);

}  // namespace starfix::nav
