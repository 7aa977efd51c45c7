#pragma once
// Sub-pixel centroiding behind one interface (LOST's CentroidAlgorithm idea). Every centroider returns a position
// in the pixel convention, a flux (DN above background), and an estimated 2x2 covariance (px^2).
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "starfix/starid/background.hpp"

namespace starfix::starid {

struct CentroidOptions {
  double psf_sigma_px = 0.8;     // PSF width (the Gaussian fit may fit it instead)
  int window_px = 0;             // window size (odd); 0 = the algorithm's default
  double threshold_sigma = 3.0;  // thresholded CoG: pixels above background + k rms
  double gain_dn_per_e = 0.30;   // for the shot noise of the star itself in the weights and covariances
  double prnu = 0.0;             // pixel response non-uniformity (rms fraction): noise (prnu * star)^2 per pixel
  int max_iterations = 30;
  double saturation_dn = 1e30;   // pixels at or above are left out of fits (their value is not the model's)
  bool photon_transfer = false;  // Gaussian fits also return the photon-transfer sums (CentroidResult), ~+30 %
  // gauss and gauss_free fit a background plane and its curvature instead of a level where the background map's
  // slope at the star would bias a level fit's position by more than this (Mahalanobis, in position sigmas): the
  // limb glow.
  double plane_bias_sigma = 0.03;
};

struct CentroidResult {
  bool ok = false;
  double x = 0.0, y = 0.0;                            // pixel convention
  double flux_dn = 0.0;                               // integrated DN above background
  double background_dn = 0.0;                         // local background used
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();  // px^2
  double snr = 0.0;                                   // flux over its standard deviation
  double fitted_sigma_px = 0.0;                       // Gaussian fits only
  int iterations = 0;
  bool fitted_plane =
      false;  // Gaussian fits: a background plane (and curvature) was fitted under the star, not a level
  // Gaussian fits: the photon-transfer sums of the fit's pixels, sum (r^2/(1-h) - rms^2) m and sum m^2 (r the
  // residual, h its leverage, m the star model): their ratio estimates the gain in DN per electron (the residual
  // variance beyond the background's grows as gain * signal).
  double excess_var_dot_model = 0.0;
  double model_squared = 0.0;
};

class Centroider {
 public:
  virtual ~Centroider() = default;
  // Measures the source whose peak pixel is near (x0, y0). img: CV_32F in DN.
  virtual CentroidResult measure(const cv::Mat& img, const BackgroundMap& bg, int x0, int y0) const = 0;
  virtual std::string name() const = 0;
};

// Names: cog (centre of gravity, window_px, default 5), cog3, cog5, cog7 (fixed windows), tcog (thresholded CoG), iwc
// (iteratively weighted, SExtractor-windowed), gauss (pixel-integrated Gaussian LM fit, known sigma, on a background
// level, or on a plane and its curvature along the slope where the background slopes: the default), gauss_level,
// gauss_plane and gauss_glow (always a level, a plane, a plane and curvature), gauss_free (sigma fitted too, the
// background chosen as gauss). Throws std::invalid_argument for an unknown name.
std::unique_ptr<Centroider> make_centroider(const std::string& name, const CentroidOptions& o);
std::vector<std::string> centroider_names();

}  // namespace starfix::starid
