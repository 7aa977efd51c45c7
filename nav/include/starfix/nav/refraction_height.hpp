#pragma once
// The apparent-height observation of one refraction star (models.md section 3):
//   z = h_a(geometry: SINS position, catalogue direction, measured R) - h_a(fitted atmosphere, measured R).
// The geometric side is the geodetic height above WGS84 of the straight asymptote u_obs = cos R u + sin R up from
// the SINS position (up: away from the Earth, perpendicular to u, in the plane of the observer and the star); the
// model side is RefractionFitModel's h_a with the ellipsoid's local radius. H = [n^T, 0, 0, 0, 0], n the ellipsoid
// normal at the tangent point (the envelope theorem: the lowest point of a line moves with the observer along n).
// R is measured in the image against the unrefracted stars of the same frame, so the SINS attitude does not enter.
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

// The apparent direction of a star raised by R away from the Earth, seen from r_s_i.
Vec3 raised_direction(const Vec3& r_s_i, const Vec3& u_star_i, double refraction_rad);
// The refraction angle of an observed direction: its elevation above u_star_i in the plane of u_star_i and the
// away-from-Earth vertical (the lateral component, which refraction does not produce, is ignored).
double refraction_angle(const Vec3& r_s_i, const Vec3& u_star_i, const Vec3& u_obs_i);

}  // namespace starfix::nav
