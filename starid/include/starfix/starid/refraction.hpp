#pragma once
// Refraction measurements from a solved limb frame: catalogue stars whose rays graze the atmosphere are searched
// for where the estimator's refraction model puts them (raised away from the Earth), never used for attitude, and
// measured: refraction angle R with its sigma, observed direction, and the tangent height the fitted model implies.
#include <cstdint>
#include <vector>

#include "starfix/catalog/apparent.hpp"
#include "starfix/catalog/sky_index.hpp"
#include "starfix/core/camera.hpp"
#include "starfix/core/limb.hpp"
#include "starfix/starid/extract.hpp"
#include "starfix/starid/identify.hpp"

namespace starfix::starid {

struct RefractionOptions {
  double min_height_m = 12e3;  // catalogue stars whose straight rays graze between these heights are searched
  double max_height_m = 60e3;
  double mag_max = 7.0;
  double lateral_gate_px = 1.0;     // across the vertical (plus 3 sigma)
  double along_min_fraction = 0.5;  // along the vertical: between these fractions of the predicted shift
  double along_max_fraction = 1.5;  // (the fit and the truth differ by < 10 % in R over 15-50 km)
  double along_slack_px = 0.5;      // (plus this and 3 sigma)
};

struct RefractionMeasurement {
  std::int64_t id = 0;  // catalogue id
  int detection = -1;   // index into the detections
  double x_px = 0.0, y_px = 0.0;
  double refraction_rad = 0.0;     // measured R (angle from the apparent catalogue direction, positive upwards)
  double sigma_rad = 0.0;          // from the centroid covariance and the attitude covariance along the vertical
  double predicted_rad = 0.0;      // what the estimator's model expected
  double tangent_height_m = 0.0;   // h_g from the fitted model at the measured R
  double apparent_height_m = 0.0;  // h_a from the fitted model
  Vec3 u_obs_i = Vec3::UnitX();    // observed direction, inertial
  Vec3 u_star_i = Vec3::UnitX();   // catalogue apparent direction
};

std::vector<RefractionMeasurement> measure_refraction(const std::vector<MeasuredStar>& stars, const Solution& solution,
                                                      const catalog::SkyIndex& index, const catalog::ApparentPlace& ap,
                                                      const ObserverGeometry& geo, const CameraModel& camera,
                                                      const RefractionOptions& o = {});

}  // namespace starfix::starid
