#pragma once
// The refraction-star observation (models.md section 3). Its model is the apparent-height residual
//   f(R) = h_a(geometry: SINS position, catalogue direction, R) - h_a(fitted atmosphere, R)
// where the geometric side is the geodetic height above WGS84 of the straight asymptote u_obs = cos R u + sin R up
// from the SINS position (up: away from the Earth, perpendicular to u, in the plane of the observer and the star) and
// the model side is the fit's h_a with the ellipsoid's local radius; df/dr = n^T, n the ellipsoid normal at the
// tangent point (the envelope theorem: the lowest point of a line moves with the observer along n).
// The filter fuses the angle: R measured minus the root of f (predict_refraction, docs/nav.md says why).
#include <memory>

#include "starfix/core/atmosphere.hpp"
#include "starfix/core/limb.hpp"
#include "starfix/core/rotation.hpp"

namespace starfix::nav {

struct RefractionObservation {
  Vec3 u_star_i = Vec3::UnitX();  // catalogue (unrefracted, apparent-place) direction
  double refraction_rad = 0.0;    // measured R
  double sigma_rad = 0.0;         // its 1 sigma
  // From images: the refracted star's direction in the sensor frame and its centroid-only sigma along the
  // vertical. The filter then forms R with its own attitude (the paper's lever-arm term), so the measurement noise
  // is the centroid's alone and independent of the same frame's attitude measurement.
  bool has_sensor_direction = false;
  Vec3 u_obs_s = Vec3::UnitZ();
  double sigma_centroid_rad = 0.0;
  // A part common_fraction x the centroid sigma of the error is common to the star's frames in a window (the scene is
  // static there: measured on images, docs/e2e.md). The filter weighs it by the frames it will fuse (navigator.hpp).
  double common_fraction = 0.0;
};

struct HeightMeasurement {
  double z_m = 0.0;  // geometric minus model apparent height
  Eigen::RowVector3d H_r = Eigen::RowVector3d::Zero();
  double sigma_m = 0.0;  // from sigma_R through dz/dR, and the model error
  double h_a_geometric_m = 0.0, h_a_model_m = 0.0, h_g_model_m = 0.0;
  double dz_dR_m = 0.0;
};

// The estimator's refraction model: the tangent and apparent heights implied by a bending angle.
class HeightModel {
 public:
  virtual ~HeightModel() = default;
  virtual double tangent_height_m(double R_rad) const = 0;
  virtual double apparent_height_m(double R_rad, double r0_m) const = 0;
};

// The paper's empirical fit (the default estimator model).
class FittedHeightModel final : public HeightModel {
 public:
  explicit FittedHeightModel(RefractionFitModel fit = {}) : fit_(fit) {}
  double tangent_height_m(double R_rad) const override { return fit_.tangent_height_m(R_rad); }
  double apparent_height_m(double R_rad, double r0_m) const override { return fit_.apparent_height_m(R_rad, r0_m); }

 private:
  RefractionFitModel fit_;
};

// The ray-traced truth inverted (R -> h_g by bisection): a diagnostic that removes the model error.
class RayTracedHeightModel final : public HeightModel {
 public:
  explicit RayTracedHeightModel(std::shared_ptr<const RefractionTable> table) : table_(std::move(table)) {}
  double tangent_height_m(double R_rad) const override;
  double apparent_height_m(double R_rad, double r0_m) const override;

 private:
  std::shared_ptr<const RefractionTable> table_;
};

HeightMeasurement apparent_height_measurement(const Vec3& r_s_i, const Mat3& C_e_i, const RefractionObservation& obs,
                                              const HeightModel& model, double model_sigma_m);

// The refraction angle the model predicts for a star seen from r_s_i: the root of
//   f(R) = h_geo(r_s_i, u_obs(R)) - h_model(R) - h_bias_m = 0
// (f' = L + H/R > 0, so the root is unique). The filter fuses z = R_measured - R_predicted: the centroid noise is
// additive and Gaussian in R, its weight does not depend on the noise, and the star's height band is decided by the
// state, not by the noisy R (in the height domain, h = 57.08 km - 6.441 km ln R of a faint star at 45 km, R ~ 7" +- 3",
// is skewed and biased by H sigma^2 / 2R^2 ~ 0.6 km, and its variance was computed at the noisy R).
// R_guess_rad (e.g. the measured R) only starts the iteration.
struct RefractionPrediction {
  bool valid = false;  // the root exists in (0, 1 deg) and the ray does not hit the Earth
  double R_rad = 0.0;
  double h_g_model_m = 0.0;  // the model's tangent height at R
  double df_dR_m = 0.0;      // f' = L + H/R at the root (metres per radian)
  // dR/d(position) and dR/d(bias) at the root: -(df/dx) / f' with df/dr = n^T (the envelope theorem), df/db = -1.
  Eigen::RowVector3d dR_dr = Eigen::RowVector3d::Zero();
  double dR_dbias = 0.0;
};
RefractionPrediction predict_refraction(const Vec3& r_s_i, const Mat3& C_e_i, const Vec3& u_star_i,
                                        const HeightModel& model, double h_bias_m, double R_guess_rad = 0.0);

// The apparent direction of a star raised by R away from the Earth, seen from r_s_i.
Vec3 raised_direction(const Vec3& r_s_i, const Vec3& u_star_i, double refraction_rad);
// The refraction angle of an observed direction: its elevation above u_star_i in the plane of u_star_i and the
// away-from-Earth vertical (the lateral component, which refraction does not produce, is ignored).
double refraction_angle(const Vec3& r_s_i, const Vec3& u_star_i, const Vec3& u_obs_i);

}  // namespace starfix::nav
