#include "starfix/starid/calibration.hpp"

#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "starfix/core/row_loop.hpp"

namespace starfix::starid {

void CalibrationBuilder::add(const cv::Mat& dn, cv::Mat& sum, cv::Mat& sum2, int& n) {
  if (dn.empty() || dn.channels() != 1) throw std::invalid_argument("calibration: expected a single-channel frame");
  if (!dark_sum_.empty() && dn.size() != dark_sum_.size())
    throw std::invalid_argument("calibration: frame of " + std::to_string(dn.cols) + " x " + std::to_string(dn.rows) +
                                " among frames of " + std::to_string(dark_sum_.cols) + " x " +
                                std::to_string(dark_sum_.rows));
  if (!flat_sum_.empty() && dn.size() != flat_sum_.size())
    throw std::invalid_argument("calibration: frames of different sizes");
  if (dn.depth() != CV_16U && dn.depth() != CV_32F)
    throw std::invalid_argument("calibration: expected a 16-bit or float frame");
  if (sum.empty()) {
    sum = cv::Mat::zeros(dn.size(), CV_64F);
    sum2 = cv::Mat::zeros(dn.size(), CV_64F);
  }
  // One pass a frame (hundreds are taken), the sum and the sum of squares together. Doubles hold a 16-bit frame's
  // sums exactly (a square is below 2^32), whatever the number of frames.
  cv::parallel_for_(cv::Range(0, dn.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      double* s = sum.ptr<double>(y);
      double* s2 = sum2.ptr<double>(y);
      auto accumulate = [&](const auto* v) {
        for (int x = 0; x < dn.cols; ++x) {
          const double d = v[x];
          s[x] += d;
          s2[x] += d * d;
        }
      };
      dn.depth() == CV_16U ? accumulate(dn.ptr<std::uint16_t>(y)) : accumulate(dn.ptr<float>(y));
    }
  });
  ++n;
}

void CalibrationBuilder::add_dark(const cv::Mat& dn) {
  add(dn, dark_sum_, dark_sum2_, darks_);
}
void CalibrationBuilder::add_flat(const cv::Mat& dn) {
  add(dn, flat_sum_, flat_sum2_, flats_);
}

DetectorCalibration CalibrationBuilder::finish() const {
  if (darks_ < 2) throw std::invalid_argument("calibration: at least 2 dark frames are needed");
  if (flats_ < 2) throw std::invalid_argument("calibration: at least 2 flat frames are needed");
  DetectorCalibration c;
  c.dark_frames = darks_;
  c.flat_frames = flats_;
  const cv::Mat dark = dark_sum_ / darks_;
  const cv::Mat flat = flat_sum_ / flats_;
  // Per-pixel temporal variances (unbiased), averaged over the image: what the means are uncertain by.
  const double var_dark = cv::mean((dark_sum2_ - dark_sum_.mul(dark)) / (darks_ - 1))[0];
  const double var_flat = cv::mean((flat_sum2_ - flat_sum_.mul(flat)) / (flats_ - 1))[0];
  const cv::Mat signal = flat - dark;
  const double mean_signal = cv::mean(signal)[0];
  if (!(mean_signal > 0.0)) throw std::invalid_argument("calibration: the flats are no brighter than the darks");
  dark.convertTo(c.dark_dn, CV_32F);
  signal.convertTo(c.gain, CV_32F, 1.0 / mean_signal);
  // A dead pixel (no response) would divide by zero: it keeps gain 1 (its value stays the dark-corrected raw).
  c.gain.setTo(1.0f, c.gain < 0.05f);
  c.dark_mean_dn = cv::mean(dark)[0];
  c.dark_error_dn = std::sqrt(var_dark / darks_);
  c.gain_error = std::sqrt(var_flat / flats_ + var_dark / darks_) / mean_signal;
  return c;
}

namespace {

// One row of the calibration: (raw - dark) / gain + offset (core/row_loop.hpp: AVX2 and the baseline).
// Not restrict: a float frame may be calibrated in place (o == r, each pixel read before it is written).
template <class Raw>
STARFIX_ROW_LOOP void calibrate_row(const Raw* r, const float* d, const float* g, float* o, int n, float offset) {
  for (int x = 0; x < n; ++x) o[x] = (static_cast<float>(r[x]) - d[x]) / g[x] + offset;
}

}  // namespace

void apply_calibration(const DetectorCalibration& c, const cv::Mat& raw, cv::Mat& out) {
  if (c.empty()) throw std::invalid_argument("apply_calibration: empty calibration");
  if (raw.size() != c.dark_dn.size() || raw.channels() != 1 || (raw.depth() != CV_16U && raw.depth() != CV_32F))
    throw std::invalid_argument("apply_calibration: a " + std::to_string(raw.cols) + " x " + std::to_string(raw.rows) +
                                " frame for a calibration of " + std::to_string(c.dark_dn.cols) + " x " +
                                std::to_string(c.dark_dn.rows) + " (16-bit or float, one channel)");
  if (out.data != raw.data) out.create(raw.size(), CV_32F);
  const float offset = static_cast<float>(c.dark_mean_dn);
  // One pass (it runs on every frame): the corrected value in place of the raw one, rows split over threads.
  cv::parallel_for_(cv::Range(0, raw.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const float* d = c.dark_dn.ptr<float>(y);
      const float* g = c.gain.ptr<float>(y);
      float* o = out.ptr<float>(y);
      if (raw.depth() == CV_16U)
        calibrate_row(raw.ptr<std::uint16_t>(y), d, g, o, raw.cols, offset);
      else
        calibrate_row(raw.ptr<float>(y), d, g, o, raw.cols, offset);
    }
  });
}

}  // namespace starfix::starid
