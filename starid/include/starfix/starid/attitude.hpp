#pragma once
// Attitude from matched star directions. Wahba's problem: find C_s_i minimising sum_k w_k |b_k - C_s_i r_k|^2,
// with b_k the measured direction in the sensor frame and r_k the catalogue's apparent direction in the inertial
// frame. QUEST (Shuster) is the solver; the SVD method (Markley) is the reference. The final estimate refines
// QUEST by Gauss-Newton in pixel space with each star's full centroid covariance, and its covariance is the
// inverse Fisher information of the three small-angle attitude errors.
#include <Eigen/Core>
#include <vector>

#include "starfix/core/camera.hpp"
#include "starfix/core/rotation.hpp"

namespace starfix::starid {

struct VectorPair {
  Vec3 b_s;  // measured unit vector, sensor frame
  Vec3 r_i;  // reference unit vector, inertial frame
  double weight = 1.0;
};

// C_s_i by QUEST: the largest eigenvalue of Davenport's K from Newton iterations on the characteristic
// polynomial, starting at sum of weights.
Mat3 quest(const std::vector<VectorPair>& pairs);
// C_s_i by the SVD of B = sum w b r^T (the reference solution).
Mat3 svd_attitude(const std::vector<VectorPair>& pairs);

// A matched star in the image: measured pixel with its covariance, and its catalogue direction.
struct StarMatch {
  Pixel p;
  Eigen::Matrix2d cov_px = Eigen::Matrix2d::Identity();
  Vec3 r_i = Vec3::UnitZ();
  std::int64_t id = 0;
};

struct AttitudeEstimate {
  Mat3 C_s_i = Mat3::Identity();
  // Covariance of the small-angle error theta (rad^2), resolved in the sensor frame:
  // C_s_i_true = exp(-[theta x]) C_s_i_est. theta_x, theta_y: cross-boresight; theta_z: roll.
  Eigen::Matrix3d P = Eigen::Matrix3d::Identity();
  double chi2 = 0.0;  // sum of r^T S^-1 r over the matches
  std::vector<Eigen::Vector2d> residuals_px;
};

// Gauss-Newton on the pixel residuals from C_s_i_init (a few iterations), then the Fisher covariance.
AttitudeEstimate refine_attitude(const std::vector<StarMatch>& matches, const CameraModel& camera,
                                 const Mat3& C_s_i_init, int iterations = 3);

}  // namespace starfix::starid
