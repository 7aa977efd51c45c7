#pragma once
// Earth-limb geometry on the WGS84 ellipsoid and the refracted apparent direction of a grazing star.
// Tangent heights are geodetic heights above the ellipsoid (not a sphere: the geocentric radius varies by 21 km),
// computed in the Earth-fixed frame at the frame's epoch.
#include <memory>
#include <optional>
#include <vector>

#include "starfix/core/atmosphere.hpp"
#include "starfix/core/camera.hpp"
#include "starfix/core/rotation.hpp"

namespace starfix {

struct TangentPoint {
  double s_m = 0.0;             // distance along the ray from the observer to the lowest point
  Vec3 r_i = Vec3::Zero();      // lowest point, inertial
  double height_m = 0.0;        // geodetic height of the lowest point (<= 0: the ray hits the Earth)
  double local_radius_m = 0.0;  // geocentric radius of the ellipsoid below it
  bool ahead = true;            // false: the lowest point is the observer itself (the ray climbs)
};

// Lowest geodetic point of the ray r_s + s u (s >= 0). C_e_i: Earth-fixed <- inertial at the epoch.
TangentPoint tangent_point(const Vec3& r_s_i, const Vec3& u_i, const Mat3& C_e_i);

// Does the ray hit the ellipsoid (exactly, by scaling it to a sphere)?
bool ray_hits_earth(const Vec3& r_s_i, const Vec3& u_i, const Mat3& C_e_i);

// A refraction model as the limb solver needs it: the grazing ray for a tangent height, over a height range.
class RefractionModel {
 public:
  virtual ~RefractionModel() = default;
  virtual GrazingRay at(double h_g_m) const = 0;
  virtual double min_height_m() const = 0;
  virtual double max_height_m() const = 0;
};

// The truth: R(h_g), dR/dh, h_a and transmission tabulated from the ray tracer (0.25 km steps, 5-100 km).
class RefractionTable final : public RefractionModel {
 public:
  explicit RefractionTable(const RefractionAtmosphere& atm = RefractionAtmosphere::us76(), double r0_m = 6371000.0);
  // The default table (US76, 6371 km), built once per process on first use and shared: ray tracing its 381 heights
  // costs ~1 s, and a command used to build it up to four times.
  static std::shared_ptr<const RefractionTable> us76();
  GrazingRay at(double h_g_m) const override;  // linear interpolation; above the top R = 0
  double min_height_m() const override { return h0_; }
  double max_height_m() const override { return h0_ + dh_ * static_cast<double>(rays_.size() - 1); }

 private:
  double h0_ = 5000.0, dh_ = 250.0, r0_ = 6371000.0;
  std::vector<GrazingRay> rays_;
};

// The estimator's model (RefractionFitModel) in the same form, 10-80 km; no extinction.
class FittedRefraction final : public RefractionModel {
 public:
  explicit FittedRefraction(RefractionFitModel fit = {}, double r0_m = 6371000.0) : fit_(fit), r0_(r0_m) {}
  GrazingRay at(double h_g_m) const override;
  double min_height_m() const override { return 10000.0; }
  double max_height_m() const override { return 80000.0; }
  const RefractionFitModel& fit() const { return fit_; }

 private:
  RefractionFitModel fit_;
  double r0_;
};

struct RefractedStar {
  bool grazing = false;          // the straight ray passes below the table's top
  bool visible = true;           // false: occulted by the Earth or below the lowest traced height
  Vec3 u_obs_i = Vec3::UnitX();  // apparent (refracted) direction
  double tangent_height_m = 0.0, bending_rad = 0.0, apparent_height_m = 0.0;
  double attenuation = 1.0;  // dilution x transmission
};

// Solves for the apparent direction whose bent ray reaches the star: u_obs = u rotated by R(h_g) away from the
// Earth in the plane of the observer and the star, with the straight asymptote of u_obs passing at the apparent
// height h_a(h_g) (Bouguer). min_height_m hides stars whose rays graze lower.
RefractedStar refract_star(const Vec3& r_s_i, const Vec3& u_star_i, const Mat3& C_e_i, const RefractionModel& model,
                           double min_height_m = 5000.0);

// Attitude that puts the limb (tangent height h_t) across the image, offset_px below the image centre, looking
// towards azimuth_rad (from the local north, Earth-fixed, towards east) from position r_i. Image rows grow
// towards the Earth.
Quat limb_pointing(const Vec3& r_i, const Mat3& C_e_i, double azimuth_rad, double tangent_height_m, double offset_px,
                   double focal_px);
inline Quat limb_pointing(const Vec3& r_i, const Mat3& C_e_i, double azimuth_rad, double tangent_height_m,
                          double offset_px, const CameraModel& camera) {
  return limb_pointing(r_i, C_e_i, azimuth_rad, tangent_height_m, offset_px, camera.focal_px());
}

}  // namespace starfix
