#pragma once
// Dark and flat-field calibration of the detector's fixed patterns (EMVA 1288 model, render/noise.hpp): the mean
// dark frame D (offset, DSNU, dark current, hot pixels) and the relative gain G (PRNU), each the mean of frames the
// sensor takes itself: darks with the shutter closed, flats under uniform light. A frame is corrected to
//   I = (raw - D) / G + mean(D),
// which keeps the DN scale and offset, so the pipeline's background and noise model are unchanged. Without it a
// star that stays on the same pixels through a window sees the same PRNU and DSNU in every frame: an attitude
// error common to the window's frames (docs/e2e.md).
#include <opencv2/core.hpp>

namespace starfix::starid {

struct DetectorCalibration {
  cv::Mat dark_dn;            // D, CV_32F
  cv::Mat gain;               // G, CV_32F, mean 1 over the image
  double dark_mean_dn = 0.0;  // mean(D)
  // What the finite number of frames leaves: the rms error of G (a fraction: the flats' temporal noise over
  // sqrt(frames)) and of D (DN). They stay with the sensor like the patterns they replace, only smaller.
  double gain_error = 0.0;
  double dark_error_dn = 0.0;
  int dark_frames = 0;
  int flat_frames = 0;
  bool empty() const { return dark_dn.empty(); }
};

// Accumulates frames one at a time (a hundred 1024 x 1024 frames need not be kept), then forms the maps.
class CalibrationBuilder {
 public:
  void add_dark(const cv::Mat& dn);  // CV_16U or CV_32F, all frames of one size
  void add_flat(const cv::Mat& dn);
  // Throws std::invalid_argument without darks, or without flats whose mean signal is positive.
  DetectorCalibration finish() const;

 private:
  void add(const cv::Mat& dn, cv::Mat& sum, cv::Mat& sum2, int& n);
  cv::Mat dark_sum_, dark_sum2_, flat_sum_, flat_sum2_;  // CV_64F
  int darks_ = 0, flats_ = 0;
};

// out = (raw - D) / G + mean(D), CV_32F; raw CV_16U or CV_32F of the calibration's size (else invalid_argument).
void apply_calibration(const DetectorCalibration& c, const cv::Mat& raw, cv::Mat& out);

}  // namespace starfix::starid
