#pragma once
// Centroid tuning: star fields rendered with the real renderer and noise model, measured by each centroider,
// scored against truth and against the Cramer-Rao bound, over sweeps of the parameters users tune.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "starfix/core/sensor_config.hpp"

namespace starfix::sim {

// One parameter swept: psf_sigma (px), snr, mag (V, instead of snr), background (e-/px/frame), read_noise (e-),
// window (px), threshold (sigma, for tcog), gradient (the background's slope along y, e-/px per px: the limb glow's;
// the stars then sit in three rows about the image's middle, where the background is `background`), glow_scale (px:
// the background falls as the limb glow does, exp(-(y - middle) / glow_scale), from `background` at the middle row;
// its curvature across a star's window is what a fitted plane cannot follow).
struct Sweep {
  std::string name;
  std::vector<double> values;
};
// "name=a:b:step" (inclusive) or "name=v1,v2,...". Throws std::invalid_argument naming the text at fault.
Sweep parse_sweep(const std::string& text);

struct TunePoint {
  std::map<std::string, double> params;  // the swept values of this point
};
std::vector<TunePoint> sweep_points(const std::vector<Sweep>& sweeps);

struct TuneSettings {
  SensorConfig sensor;
  std::vector<std::string> algorithms{"cog5", "iwc", "gauss"};
  int stars = 2000;  // per point
  std::uint64_t seed = 1;
  bool fixed_patterns = false;      // false: a calibrated sensor (no PRNU, DSNU, hot pixels)
  std::string rasterizer = "auto";  // render::make_rasterizer's names
  int scurve_bins = 20;
};

struct TuneRow {
  std::string algorithm;
  double psf_sigma_px = 0, snr = 0, flux_e = 0, background_e = 0, read_noise_e = 0;
  int window_px = 0;
  double threshold_sigma = 0;
  int n_stars = 0, failures = 0;
  double saturated_fraction = 0;  // stars whose brightest pixel exceeds full well or the ADC range
  double gradient_e_px = 0;
  double glow_scale_px = 0;  // 0: no glow profile
  double rms_error_px = 0, crlb_px = 0, ratio = 0;
  double bias_px = 0;    // |mean error|
  double bias_y_px = 0;  // mean error along y (up a gradient: positive)
  // The part of the y error that the star's sub-pixel phase along y decides: the RMS over phase bins of each bin's
  // mean y error (bias_y_px included), less the bins' own noise (an estimate; 0 when the noise covers it). The same
  // star at the same phase has it in every frame: no number of frames averages it away.
  double phase_bias_y_px = 0;
  double plane_fraction = 0;           // share of the stars measured with a background plane (Gaussian fits)
  std::vector<double> scurve_bias_px;  // mean x error per sub-pixel phase bin
  std::vector<int> scurve_n;
};

// Evaluates every algorithm at one point (deterministic for a seed and point index).
std::vector<TuneRow> run_tune_point(const TuneSettings& s, const TunePoint& p, std::size_t point_index);

}  // namespace starfix::sim
