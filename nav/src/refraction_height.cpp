#include "starfix/nav/refraction_height.hpp"

#include <cmath>

#include "starfix/core/earth.hpp"
#include "starfix/core/limb.hpp"

namespace starfix::nav {

double RayTracedHeightModel::tangent_height_m(double R_rad) const {
  double lo = table_->min_height_m(), hi = table_->max_height_m();
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (table_->at(mid).bending_rad > R_rad ? lo : hi) = mid;  // R falls with height
  }
  return 0.5 * (lo + hi);
}

double RayTracedHeightModel::apparent_height_m(double R_rad, double /*r0_m*/) const {
  return table_->at(tangent_height_m(R_rad)).apparent_height_m;
}

Vec3 raised_direction(const Vec3& r_s_i, const Vec3& u_star_i, double refraction_rad) {
  const Vec3 u = u_star_i.normalized();
  const Vec3 p = r_s_i - r_s_i.dot(u) * u;  // the straight line's closest point to the geocentre
  const Vec3 up = p.normalized();
  return std::cos(refraction_rad) * u + std::sin(refraction_rad) * up;
}

double refraction_angle(const Vec3& r_s_i, const Vec3& u_star_i, const Vec3& u_obs_i) {
  const Vec3 u = u_star_i.normalized();
  const Vec3 up = (r_s_i - r_s_i.dot(u) * u).normalized();
  return std::atan2(u_obs_i.dot(up), u_obs_i.dot(u));
}

HeightMeasurement apparent_height_measurement(const Vec3& r_s_i, const Mat3& C_e_i, const RefractionObservation& obs,
                                              const HeightModel& fit, double model_sigma_m) {
  auto z_of = [&](double R, TangentPoint* tp_out, double* h_geo, double* h_mod) {
    const TangentPoint tp = tangent_point(r_s_i, raised_direction(r_s_i, obs.u_star_i, R), C_e_i);
    const double h_model = fit.apparent_height_m(R, tp.local_radius_m);
    if (tp_out) *tp_out = tp;
    if (h_geo) *h_geo = tp.height_m;
    if (h_mod) *h_mod = h_model;
    return tp.height_m - h_model;
  };
  HeightMeasurement m;
  TangentPoint tp;
  m.z_m = z_of(obs.refraction_rad, &tp, &m.h_a_geometric_m, &m.h_a_model_m);
  m.h_g_model_m = fit.tangent_height_m(obs.refraction_rad);
  const double dR = 1e-7;
  m.dz_dR_m = (z_of(obs.refraction_rad + dR, nullptr, nullptr, nullptr) -
               z_of(obs.refraction_rad - dR, nullptr, nullptr, nullptr)) /
              (2.0 * dR);
  m.sigma_m = std::hypot(m.dz_dR_m * obs.sigma_rad, model_sigma_m);
  const Geodetic g = geodetic_from_ecef(C_e_i * tp.r_i);
  const Vec3 n_e(std::cos(g.lat_rad) * std::cos(g.lon_rad), std::cos(g.lat_rad) * std::sin(g.lon_rad),
                 std::sin(g.lat_rad));
  m.H_r = (C_e_i.transpose() * n_e).transpose();
  return m;
}

}  // namespace starfix::nav
