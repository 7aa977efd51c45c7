#pragma once
// Scoring of `starfix process` results against the truth that `starfix render` writes into each frame: the
// attitudes (correct, false, unsolved; errors against the reported covariance) and the refraction stars (normalised
// errors, recall, sigmas against the Cramer-Rao bound of each star's image).
#include <set>
#include <string>
#include <vector>

#include "starfix/core/sensor_config.hpp"

namespace starfix::sim {

struct AttitudeScore {
  int frames = 0, correct = 0, wrong = 0, unsolved = 0;
  double cross_rms_arcsec = 0.0;            // per axis
  double predicted_cross_rms_arcsec = 0.0;  // from the reported covariances
  double roll_rms_arcsec = 0.0;
  double nees_mean = 0.0;  // 3 degrees of freedom
  double solve_ms_median = 0.0, solve_ms_p99 = 0.0;
  std::set<std::string> correct_frames;
  std::string per_frame_csv;  // frame,status,error_cross_arcsec,error_roll_arcsec,nees (status error: a bad row)
  // Rows that could not be scored (a frame missing or unreadable, a number that is none, a quaternion that is not a
  // rotation, a covariance that is not one), each naming the file and line; the other rows are scored.
  std::vector<std::string> bad_rows;
};

// results_csv: the CSV of `starfix process`; frames_dir: the folder of its FITS frames. A solution further than
// false_threshold_arcsec from the truth is false. Throws std::runtime_error for a results file that cannot be read
// (missing, no header, a column missing); a bad row goes into bad_rows.
AttitudeScore score_attitudes(const std::string& results_csv, const std::string& frames_dir,
                              double false_threshold_arcsec);

struct RefractionScore {
  int measured = 0, unrefracted = 0;
  double mean_normalised = 0.0, rms_normalised = 0.0;
  // Recall of grazing stars at 20-50 km with SNR >= 10 on their measured local background; the same with the SNR
  // of the dark sky alone; and without unresolved pairs (another star within 2 px, at least a tenth as bright).
  int eligible = 0, recalled = 0, eligible_dark = 0, recalled_dark = 0, eligible_resolved = 0, recalled_resolved = 0;
  // V <= 5: the reported sigmas, each star's Cramer-Rao bound (arcsec), and the sigmas of those grazing >= 40 km.
  double max_sigma_bright_arcsec = 0.0;
  int bright = 0;
  std::vector<double> sigma_bright_arcsec, crlb_bright_arcsec, sigma_bright_high_arcsec;
};

// refraction_csv: `process --refraction-out`; only the frames in `solved` are scored. The sensor gives the read
// noise and PSF of the Cramer-Rao bound and the DN-to-electron scale of the local background.
RefractionScore score_refraction(const std::string& refraction_csv, const std::string& frames_dir,
                                 const std::set<std::string>& solved, const SensorConfig& sensor);

// The median (NaN when empty).
double median(std::vector<double> v);

}  // namespace starfix::sim
