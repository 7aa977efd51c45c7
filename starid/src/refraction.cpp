#include "starfix/starid/refraction.hpp"

#include <cmath>
#include <numbers>

#include "starfix/core/earth.hpp"

namespace starfix::starid {

std::vector<RefractionMeasurement> measure_refraction(const std::vector<MeasuredStar>& stars, const Solution& sol,
                                                      const catalog::SkyIndex& index, const catalog::ApparentPlace& ap,
                                                      const ObserverGeometry& geo, const CameraModel& camera,
                                                      const RefractionOptions& o) {
  std::vector<RefractionMeasurement> out;
  if (sol.status != SolveStatus::kOk) return out;
  const FittedRefraction model;
  std::vector<bool> used(stars.size(), false);
  for (int d : sol.detection_index) used[static_cast<std::size_t>(d)] = true;
  // Stars just below the field can be raised into it.
  catalog::FieldOfView fov{sol.q_i_s, camera.fov_x_rad(), camera.fov_y_rad(), 0.6 * std::numbers::pi / 180.0};
  for (const auto& f : index.field(fov, o.mag_max, ap)) {
    const double s0 = -geo.r_i.dot(f.u_i);
    if (s0 <= 0.0 || (geo.r_i + s0 * f.u_i).norm() > wgs84::kA + o.max_height_m + 30e3) continue;
    const TangentPoint straight = tangent_point(geo.r_i, f.u_i, geo.C_e_i);
    if (!straight.ahead || straight.height_m > o.max_height_m || straight.height_m < -40e3) continue;
    // A close companion would bias the centroid far beyond its covariance (as for attitude stars).
    if (index.cone(f.u_i, 5.0 / camera.focal_px(), f.vmag + 3.0).size() > 1) continue;
    const RefractedStar pred = refract_star(geo.r_i, f.u_i, geo.C_e_i, model, o.min_height_m);
    if (!pred.grazing || !pred.visible || pred.tangent_height_m < o.min_height_m) continue;
    const auto p_cat = camera.project(sol.C_s_i * f.u_i);
    const auto p_pred = camera.project(sol.C_s_i * pred.u_obs_i);
    if (!p_cat || !p_pred || !camera.inside(*p_pred)) continue;
    // The vertical in the image: from the unrefracted towards the refracted position.
    Eigen::Vector2d v(p_pred->x - p_cat->x, p_pred->y - p_cat->y);
    const double shift_px = v.norm();
    if (shift_px < 1e-6) continue;
    v /= shift_px;
    int best = -1;
    double best_d = INFINITY;
    for (std::size_t k = 0; k < stars.size(); ++k) {
      if (used[k]) continue;
      const Eigen::Vector2d d(stars[k].x - p_cat->x, stars[k].y - p_cat->y);
      const double along = d.dot(v);
      const double lateral = std::abs(d.x() * v.y() - d.y() * v.x());
      const double sigma = std::sqrt(stars[k].cov.trace());
      if (lateral > o.lateral_gate_px + 3.0 * sigma) continue;
      // Along the vertical: the fitted model may be off by a factor ~1.6 in R (3 km in h_g), plus the noise.
      const double slack = o.along_slack_px + 3.0 * sigma;
      if (along < o.along_min_fraction * shift_px - slack || along > o.along_max_fraction * shift_px + slack) continue;
      const double dist = std::hypot(stars[k].x - p_pred->x, stars[k].y - p_pred->y);
      if (dist < best_d) best_d = dist, best = static_cast<int>(k);
    }
    if (best < 0) continue;
    used[static_cast<std::size_t>(best)] = true;
    const MeasuredStar& s = stars[static_cast<std::size_t>(best)];
    RefractionMeasurement m;
    m.id = f.id;
    m.detection = best;
    m.x_px = s.x;
    m.y_px = s.y;
    m.u_star_i = f.u_i;
    m.u_obs_i = sol.C_s_i.transpose() * camera.unproject({s.x, s.y});
    // R is the component along the vertical through the tangent point: the whole angle to the catalogue direction
    // would add the across-vertical centroid noise in quadrature (a positive bias wherever R ~ sigma, above 45 km).
    const Vec3 up = (straight.r_i.normalized() - straight.r_i.normalized().dot(f.u_i) * f.u_i).normalized();
    m.refraction_rad = std::atan2(m.u_obs_i.dot(up), m.u_obs_i.dot(f.u_i));
    m.predicted_rad = pred.bending_rad;
    // Sigma along the vertical: the centroid's, and the attitude's projected through d pixel / d theta.
    const Vec3 u_s = sol.C_s_i * f.u_i;
    const Eigen::Matrix<double, 2, 3> J_pu = camera.projection_jacobian(u_s);
    const Eigen::Matrix<double, 2, 3> H = J_pu * skew(u_s);
    const double var_px = v.dot(s.cov * v) + v.dot(H * sol.P * H.transpose() * v);
    m.sigma_rad = std::sqrt(var_px) / camera.focal_px();
    // The fitted model is defined for R > 0 only (a noisy measurement of a tiny R can come out negative).
    m.tangent_height_m = m.refraction_rad > 0.0 ? model.fit().tangent_height_m(m.refraction_rad) : std::nan("");
    m.apparent_height_m = m.refraction_rad > 0.0
                              ? model.fit().apparent_height_m(m.refraction_rad, straight.local_radius_m)
                              : std::nan("");
    out.push_back(m);
  }
  return out;
}

}  // namespace starfix::starid
