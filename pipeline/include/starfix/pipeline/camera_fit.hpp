#pragma once
// Camera calibration from sky images: focal length, principal point and radial (k1, k2) and tangential (p1, p2)
// distortion fitted by least squares over every matched star of every image, jointly with each image's attitude.
// The residual of a star is its measured pixel minus the projection of its catalogue direction, whitened by the
// centroid covariance. Parameters the data do not determine (sigma above their limit) and tangential terms that
// are not significant (|p| < 3 sigma) stay at their initial values and are reported as fixed.
#include <string>
#include <vector>

#include "starfix/core/camera.hpp"
#include "starfix/starid/attitude.hpp"

namespace starfix::pipeline {

struct CalibrationImage {
  Mat3 C_s_i = Mat3::Identity();           // the attitude it was solved with (the fit's starting point)
  std::vector<starid::StarMatch> matches;  // measured pixel, its covariance, catalogue direction (inertial)
};

// The camera parameters in fit order.
enum CameraParameter { kFocal, kCx, kCy, kK1, kK2, kP1, kP2, kCameraParameters };
const char* camera_parameter_name(int p);  // focal_px, cx_px, cy_px, k1, k2, p1, p2

struct CameraFitOptions {
  // A parameter whose sigma exceeds its limit is not determined by the data and stays fixed.
  double max_sigma[kCameraParameters] = {50.0, 5.0, 5.0, 0.05, 0.2, 1e-3, 1e-3};
  bool tangential = true;  // try p1, p2 (kept only when significant)
  int iterations = 30;
  // Stars whose whitened residual under the fitted camera exceeds chi^2(2 dof) at 1e-4 are outliers (a false or
  // blended match): dropped and the fit repeated.
  double outlier_chi2 = 18.42;
};

struct CameraFit {
  CameraConfig camera;                   // the fitted camera (fov_x_deg from the fitted focal length)
  double value[kCameraParameters] = {};  // focal_px, cx, cy, k1, k2, p1, p2
  double sigma[kCameraParameters] = {};  // 1 sigma (0 when fixed)
  bool fixed[kCameraParameters] = {};
  std::string why_fixed[kCameraParameters];
  double fov_x_sigma_deg = 0.0;
  double rms_px = 0.0;  // of the residuals (both axes)
  double chi2_per_dof = 0.0;
  int images = 0, stars = 0;
  int outliers = 0;         // matches dropped as outliers
  std::vector<Mat3> C_s_i;  // the images' refined attitudes
};

// Throws std::invalid_argument when there are fewer than 2 images or fewer residuals than parameters.
CameraFit fit_camera(const CameraConfig& initial, const std::vector<CalibrationImage>& images,
                     const CameraFitOptions& o = {});

}  // namespace starfix::pipeline
