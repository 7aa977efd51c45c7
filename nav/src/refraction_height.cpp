#include "starfix/nav/refraction_height.hpp"

#include <cmath>
#include <numbers>

#include "starfix/core/earth.hpp"
#include "starfix/core/limb.hpp"
#include "starfix/core/units.hpp"

namespace starfix::nav {

namespace {
// The WGS84 ellipsoid normal below r_i, in i: the lowest point of a line moves with the observer along it.
Vec3 ellipsoid_normal_i(const Vec3& r_i, const Mat3& C_e_i) {
  const Geodetic g = geodetic_from_ecef(C_e_i * r_i);
  const Vec3 n_e(std::cos(g.lat_rad) * std::cos(g.lon_rad), std::cos(g.lat_rad) * std::sin(g.lon_rad),
                 std::sin(g.lat_rad));
  return C_e_i.transpose() * n_e;
}
}  // namespace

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
  m.H_r = ellipsoid_normal_i(tp.r_i, C_e_i).transpose();
  return m;
}

RefractionPrediction predict_refraction(const Vec3& r_s_i, const Mat3& C_e_i, const Vec3& u_star_i,
                                        const HeightModel& model, double h_bias_m, double R_guess_rad) {
  RefractionPrediction p;
  auto f_of = [&](double R, TangentPoint* tp_out) {
    const TangentPoint tp = tangent_point(r_s_i, raised_direction(r_s_i, u_star_i, R), C_e_i);
    if (tp_out) *tp_out = tp;
    return tp.height_m - model.apparent_height_m(R, tp.local_radius_m) - h_bias_m;
  };
  // Safeguarded Newton on f, increasing in R: f -> -inf as R -> 0 (the model's h_g grows as -ln R).
  double lo = 1e-3 * kArcsec, hi = 3600.0 * kArcsec;
  if (!(f_of(lo, nullptr) < 0.0) || !(f_of(hi, nullptr) > 0.0)) return p;
  double R = R_guess_rad > lo && R_guess_rad < hi ? R_guess_rad : std::sqrt(lo * hi), f = f_of(R, nullptr), df = 0.0;
  for (int it = 0; it < 100; ++it) {
    (f < 0.0 ? lo : hi) = R;
    const double dR = 1e-6 * R;
    df = (f_of(R + dR, nullptr) - f) / dR;
    double next = R - f / df;
    if (!(next > lo && next < hi)) next = std::sqrt(lo * hi);  // Newton left the bracket: bisect in ln R
    const bool done = std::abs(next - R) < 1e-9 * kArcsec;
    R = next;
    f = f_of(R, nullptr);
    if (done) break;
  }
  TangentPoint tp;
  f_of(R, &tp);
  if (!(df > 0.0) || !tp.ahead || tp.height_m <= 0.0) return p;
  p.valid = true;
  p.R_rad = R;
  p.h_g_model_m = model.tangent_height_m(R);
  p.df_dR_m = df;
  p.dR_dr = -ellipsoid_normal_i(tp.r_i, C_e_i).transpose() / df;
  p.dR_dbias = 1.0 / df;
  return p;
}

}  // namespace starfix::nav
