#include "starfix/core/limb.hpp"

#include <algorithm>
#include <cmath>

#include "starfix/core/earth.hpp"

namespace starfix {

TangentPoint tangent_point(const Vec3& r_s_i, const Vec3& u_i, const Mat3& C_e_i) {
  const Vec3 r = C_e_i * r_s_i, u = (C_e_i * u_i).normalized();
  TangentPoint tp;
  double s0 = -r.dot(u);  // the sphere's answer
  if (s0 <= 0.0) {
    tp.ahead = false;
    s0 = 0.0;
  }
  const double lo = std::max(0.0, s0 - 3.0e5), hi = s0 + 3.0e5;
  // The gradient of the geodetic height is the ellipsoid's unit normal n at the foot, so the lowest point is where
  // h'(s) = n . u = 0, and h'' = (1 - (n . u)^2) / rho with rho the ray's radius of curvature there, within 2 % of the
  // geocentric distance: Newton's steps with that slope gain ~2 digits each (7 conversions to 1 mm, where a
  // golden-section search needs 30 to 0.5 m).
  double s = s0;
  Geodetic geo;
  bool converged = false;
  for (int it = 0; it < 30 && tp.ahead; ++it) {
    const Vec3 p = r + s * u;
    geo = geodetic_from_ecef(p);
    const Vec3 n(std::cos(geo.lat_rad) * std::cos(geo.lon_rad), std::cos(geo.lat_rad) * std::sin(geo.lon_rad),
                 std::sin(geo.lat_rad));
    const double slope = n.dot(u);
    const double step = -slope * p.norm() / std::max(1.0 - slope * slope, 1e-3);
    s = std::clamp(s + step, lo, hi);
    if (std::abs(step) < 1e-3) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    // The ray climbs from the observer (or Newton's steps left the bracket): golden-section search on h(s), which
    // is unimodal.
    auto height = [&](double x) { return geodetic_from_ecef(r + x * u).h_m; };
    double a = lo, b = hi;
    constexpr double g = 0.6180339887498949;
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = height(x1), f2 = height(x2);
    while (b - a > 0.5) {
      if (f1 < f2) {
        b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = height(x1);
      } else {
        a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = height(x2);
      }
    }
    s = 0.5 * (a + b);
  }
  tp.s_m = s;
  if (tp.s_m < 1.0) tp.ahead = false;
  const Vec3 p_e = r + tp.s_m * u;
  geo = geodetic_from_ecef(p_e);
  tp.height_m = geo.h_m;
  tp.local_radius_m = ecef_from_geodetic({geo.lat_rad, geo.lon_rad, 0.0}).norm();
  tp.r_i = C_e_i.transpose() * p_e;
  return tp;
}

bool ray_hits_earth(const Vec3& r_s_i, const Vec3& u_i, const Mat3& C_e_i) {
  // Scale z by a/b: the ellipsoid becomes a sphere of radius a.
  const Vec3 r = C_e_i * r_s_i, u = C_e_i * u_i;
  const double k = wgs84::kA / wgs84::kB;
  const Vec3 p(r.x(), r.y(), r.z() * k), d(u.x(), u.y(), u.z() * k);
  const double b = p.dot(d), c = p.squaredNorm() - wgs84::kA * wgs84::kA;
  const double disc = b * b - d.squaredNorm() * c;
  return disc >= 0.0 && (-b - std::sqrt(disc)) > 0.0;
}

RefractionTable::RefractionTable(const RefractionAtmosphere& atm, double r0_m) : r0_(r0_m) {
  for (double h = h0_; h <= 100000.0 + 1.0; h += dh_) rays_.push_back(trace_grazing_ray(atm, h, r0_m));
}

std::shared_ptr<const RefractionTable> RefractionTable::us76() {
  static const auto table = std::make_shared<const RefractionTable>();  // thread-safe initialisation
  return table;
}

GrazingRay RefractionTable::at(double h) const {
  if (h >= max_height_m()) {
    GrazingRay g;
    g.tangent_height_m = g.apparent_height_m = h;
    return g;
  }
  const double f = std::clamp((h - h0_) / dh_, 0.0, static_cast<double>(rays_.size() - 1));
  const std::size_t i = std::min(static_cast<std::size_t>(f), rays_.size() - 2);
  const double t = f - static_cast<double>(i);
  const GrazingRay &a = rays_[i], &b = rays_[i + 1];
  GrazingRay g;
  g.tangent_height_m = h;
  // R is close to exponential in h: interpolate its logarithm.
  g.bending_rad = std::exp((1 - t) * std::log(a.bending_rad) + t * std::log(b.bending_rad));
  g.dR_dh = (1 - t) * a.dR_dh + t * b.dR_dh;
  g.apparent_height_m =
      h + ((1 - t) * (a.apparent_height_m - a.tangent_height_m) + t * (b.apparent_height_m - b.tangent_height_m));
  g.transmission = std::exp((1 - t) * std::log(a.transmission) + t * std::log(b.transmission));
  return g;
}

GrazingRay FittedRefraction::at(double h_g_m) const {
  GrazingRay g;
  g.tangent_height_m = h_g_m;
  g.bending_rad = fit_.bending_rad(h_g_m);
  g.apparent_height_m = fit_.apparent_height_m(g.bending_rad, r0_);
  g.dR_dh = -g.bending_rad / (fit_.b_km * 1000.0);
  return g;
}

RefractedStar refract_star(const Vec3& r_s_i, const Vec3& u_star_i, const Mat3& C_e_i, const RefractionModel& table,
                           double min_height_m) {
  RefractedStar out;
  out.u_obs_i = u_star_i;
  // Fast rejection on a sphere 30 km above the equatorial radius: rays that climb, or pass well above the table.
  const double s0 = -r_s_i.dot(u_star_i);
  if (s0 <= 0.0 || (r_s_i + s0 * u_star_i).norm() > wgs84::kA + table.max_height_m() + 30e3) return out;
  const TangentPoint straight = tangent_point(r_s_i, u_star_i, C_e_i);
  if (!straight.ahead || straight.height_m >= table.max_height_m()) return out;
  out.grazing = true;
  // "Up" at the tangent point, perpendicular to the line of sight: the star is raised along it.
  const Vec3 up = (straight.r_i.normalized() - straight.r_i.normalized().dot(u_star_i) * u_star_i).normalized();
  auto observed = [&](double R) { return (std::cos(R) * u_star_i + std::sin(R) * up).normalized(); };
  // f(h_g) = straight-line height of the raised direction - apparent height of the bent ray: decreasing in h_g.
  auto f = [&](double h_g) {
    const GrazingRay g = table.at(h_g);
    return tangent_point(r_s_i, observed(g.bending_rad), C_e_i).height_m - g.apparent_height_m;
  };
  double lo = std::max(min_height_m, table.min_height_m()), hi = table.max_height_m();
  if (f(lo) < 0.0) {
    out.visible = false;  // even the lowest usable ray cannot reach the star: occulted
    return out;
  }
  for (int it = 0; it < 40 && hi - lo > 0.5; ++it) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0.0 ? lo : hi) = mid;
  }
  const GrazingRay g = table.at(0.5 * (lo + hi));
  out.tangent_height_m = g.tangent_height_m;
  out.bending_rad = g.bending_rad;
  out.apparent_height_m = g.apparent_height_m;
  out.u_obs_i = observed(g.bending_rad);
  const double L = tangent_point(r_s_i, out.u_obs_i, C_e_i).s_m;
  out.attenuation = refractive_dilution(g, L) * g.transmission;
  return out;
}

Quat limb_pointing(const Vec3& r_i, const Mat3& C_e_i, double azimuth_rad, double tangent_height_m, double offset_px,
                   double focal_px) {
  const Vec3 up = r_i.normalized();
  const Vec3 pole_i = C_e_i.transpose() * Vec3::UnitZ();
  Vec3 north = pole_i - pole_i.dot(up) * up;
  if (north.norm() < 1e-9) north = up.unitOrthogonal();
  north.normalize();
  const Vec3 east = north.cross(up);
  const Vec3 horizontal = std::cos(azimuth_rad) * north + std::sin(azimuth_rad) * east;
  // Dip to the chosen tangent height (sphere of the local radius below), then tilt up by the offset.
  const double r_local = ecef_from_geodetic({geodetic_from_ecef(C_e_i * r_i).lat_rad, 0.0, 0.0}).norm();
  const double dip = std::acos(std::clamp((r_local + tangent_height_m) / r_i.norm(), -1.0, 1.0));
  const Vec3 grazing = std::cos(dip) * horizontal - std::sin(dip) * up;
  const Vec3 up_perp = (up - up.dot(grazing) * grazing).normalized();
  const double alpha = std::atan(offset_px / focal_px);
  const Vec3 z = std::cos(alpha) * grazing + std::sin(alpha) * up_perp;
  const Vec3 y = -(up - up.dot(z) * z).normalized();  // image rows grow towards the Earth
  const Vec3 x = y.cross(z);
  Mat3 C_i_s;
  C_i_s << x, y, z;
  return quat_from_dcm(C_i_s);
}

}  // namespace starfix
