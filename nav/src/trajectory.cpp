#include "starfix/nav/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "starfix/core/atmosphere.hpp"
#include "starfix/core/limb.hpp"
#include "starfix/core/parallel.hpp"
#include "starfix/core/units.hpp"

namespace starfix::nav {
namespace {

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// Translational dynamics of the flight for one thrust program (a0, burnout elevation).
struct Ascent {
  const TrajectorySpec& spec;
  GravityModel gravity;
  Mat3 C_e_i0;
  Vec3 up0, horizontal0, normal0;  // launch-point frame in i
  double a0 = 0.0, elevation_b = 0.0;

  Mat3 C_e_i(double t) const { return C_e_i0 * dcm_from_rotvec(-wgs84::kOmegaIe * t * gravity.pole_i); }
  double elevation(double t) const {
    const double x = (t - spec.vertical_rise_s) / (spec.burnout_s - spec.vertical_rise_s);
    return 0.5 * std::numbers::pi - (0.5 * std::numbers::pi - elevation_b) * smoothstep(x);
  }
  Vec3 thrust_direction(double t) const {
    const double e = elevation(t);
    return std::cos(e) * horizontal0 + std::sin(e) * up0;
  }
  double thrust_accel(double t) const {
    return a0 / (1.0 - (1.0 - 1.0 / spec.mass_ratio) * std::min(t, spec.burnout_s) / spec.burnout_s);
  }
  double altitude(double t, const Vec3& r) const { return geodetic_from_ecef(C_e_i(t) * r).h_m; }
  // Specific force (thrust + drag) in i; `powered` is the step's engine state.
  Vec3 specific_force(double t, const Vec3& r, const Vec3& v, bool powered) const {
    Vec3 f = powered ? Vec3(thrust_accel(t) * thrust_direction(t)) : Vec3::Zero();
    // Drag below the 100 km line only: the free flight is drag-free by construction, so the weightlessness
    // constraint holds exactly in the truth (the end altitude target keeps the re-entry at the end).
    if (r.norm() < wgs84::kA + 100e3) {
      const double h = altitude(t, r);
      if (h < 100e3) {
        const Vec3 v_rel = v - wgs84::kOmegaIe * gravity.pole_i.cross(r);
        f -= 0.5 * us76_density(std::max(h, 0.0)) * v_rel.norm() * v_rel / spec.ballistic_coeff_kg_m2;
      }
    }
    return f;
  }
  struct State {
    Vec3 r, v;
  };
  // One RK4 step; returns the specific force at the start, middle and end for Simpson's rule.
  State step(double t, const State& s, double dt, bool powered, Vec3 f_out[3]) const {
    auto acc = [&](double tt, const Vec3& r, const Vec3& v, Vec3* f) {
      *f = specific_force(tt, r, v, powered);
      return Vec3(*f + gravity.acceleration(r));
    };
    Vec3 f1, f2, f3, f4;
    const Vec3 a1 = acc(t, s.r, s.v, &f1);
    const Vec3 r2 = s.r + 0.5 * dt * s.v, v2 = s.v + 0.5 * dt * a1;
    const Vec3 a2 = acc(t + 0.5 * dt, r2, v2, &f2);
    const Vec3 r3 = s.r + 0.5 * dt * v2, v3 = s.v + 0.5 * dt * a2;
    const Vec3 a3 = acc(t + 0.5 * dt, r3, v3, &f3);
    const Vec3 r4 = s.r + dt * v3, v4 = s.v + dt * a3;
    const Vec3 a4 = acc(t + dt, r4, v4, &f4);
    if (f_out) {
      f_out[0] = f1;
      f_out[1] = 0.5 * (f2 + f3);
      f_out[2] = f4;
    }
    return {s.r + dt / 6.0 * (s.v + 2.0 * v2 + 2.0 * v3 + v4), s.v + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)};
  }
};

struct Outcome {
  double range_m = 0.0, end_alt_m = 0.0, apogee_m = 0.0, alt100_m = 0.0, burnout_alt_m = 0.0, burnout_speed = 0.0;
};

Outcome fly(const Ascent& a, const Ascent::State& s0, const Geodetic& site, double dt_powered, double dt_free) {
  Outcome o;
  Ascent::State s = s0;
  double t = 0.0;
  while (t < a.spec.end_s - 1e-9) {
    const bool powered = t < a.spec.burnout_s - 1e-9;
    double dt = powered ? std::min(dt_powered, a.spec.burnout_s - t) : std::min(dt_free, a.spec.end_s - t);
    if (t < 100.0 && t + dt > 100.0) dt = 100.0 - t;
    s = a.step(t, s, dt, powered, nullptr);
    t += dt;
    const double h = a.altitude(t, s.r);
    o.apogee_m = std::max(o.apogee_m, h);
    if (std::abs(t - 100.0) < 1e-9) o.alt100_m = h;
    if (std::abs(t - a.spec.burnout_s) < 1e-9) {
      o.burnout_alt_m = h;
      o.burnout_speed = s.v.norm();
    }
    if (h < -1000.0) break;  // impact before the end: the caller's Newton step sees a short, low flight
  }
  const Geodetic end = geodetic_from_ecef(a.C_e_i(t) * s.r);
  o.end_alt_m = end.h_m;
  o.range_m = ground_range_m(site, end);
  return o;
}

void check_spec(const TrajectorySpec& s) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("trajectory: " + what); };
  if (!(s.vertical_rise_s >= 0.0 && s.vertical_rise_s < s.burnout_s)) fail("vertical_rise_s must be in [0, burnout_s)");
  if (!(s.burnout_s > 0.0 && s.burnout_s < s.end_s)) fail("burnout_s must be in (0, end_s)");
  if (!(s.mass_ratio > 1.0)) fail("mass_ratio must be > 1");
  if (!(s.rate_hz >= 10.0)) fail("rate_hz must be >= 10");
  if (!(s.ballistic_coeff_kg_m2 > 0.0)) fail("ballistic_coeff_kg_m2 must be > 0");
  if (!(s.target_range_km > 0.0)) fail("target_range_km must be > 0");
  double prev_end = s.burnout_s;
  for (std::size_t i = 0; i < s.windows.size(); ++i) {
    const auto& w = s.windows[i];
    if (!(w.start_s >= prev_end && w.end_s > w.start_s && w.end_s <= s.end_s))
      fail("window " + std::to_string(i + 1) + " [" + std::to_string(w.start_s) + ", " + std::to_string(w.end_s) +
           "] must lie in the free flight after the previous window");
    prev_end = w.end_s;
  }
}

}  // namespace

TrajectorySpec TrajectorySpec::paper() {
  TrajectorySpec s;
  double side = 90.0;
  for (double t0 : {400.0, 1000.0, 1550.0, 2100.0, 2550.0, 2650.0}) {
    s.windows.push_back({t0, t0 + 10.0, side, 35.0, 350.0, 90.0});
    side = -side;
  }
  return s;
}

double ground_range_m(const Geodetic& a, const Geodetic& b) {
  const double dlat = b.lat_rad - a.lat_rad, dlon = b.lon_rad - a.lon_rad;
  const double h =
      std::pow(std::sin(0.5 * dlat), 2) + std::cos(a.lat_rad) * std::cos(b.lat_rad) * std::pow(std::sin(0.5 * dlon), 2);
  return 2.0 * 6371000.0 * std::asin(std::min(1.0, std::sqrt(h)));
}

Mat3 Trajectory::C_e_i(double t) const {
  return C_e_i0 * dcm_from_rotvec(-wgs84::kOmegaIe * t * gravity.pole_i);
}

std::size_t Trajectory::index(double t) const {
  const double k = std::round(t / dt);
  return static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(samples.size() - 1)));
}

const TruthSample& Trajectory::at(double t) const {
  return samples[index(t)];
}

int count_grazing_stars(const Vec3& r_i, const Mat3& C_e_i, const Mat3& C_i_s, const CameraModel& camera,
                        const std::vector<Vec3>& stars_i, double min_km, double max_km) {
  const double cos_cone = std::cos(0.75 * std::hypot(camera.fov_x_rad(), camera.fov_y_rad()));
  int n = 0;
  for (const Vec3& u : stars_i) {
    if (u.dot(C_i_s.col(2)) < cos_cone) continue;
    const auto p = camera.project(C_i_s.transpose() * u);
    if (!p || !camera.inside(*p)) continue;
    const double h = tangent_point(r_i, u, C_e_i).height_m;
    n += h >= min_km * 1e3 && h <= max_km * 1e3 ? 1 : 0;
  }
  return n;
}

ViewScore grazing_star_count(const CameraModel& camera, std::shared_ptr<const std::vector<Vec3>> stars_i, double min_km,
                             double max_km) {
  return [camera, stars_i, min_km, max_km](const Vec3& r_i, const Mat3& C_e_i, const Mat3& C_i_s) {
    return static_cast<double>(count_grazing_stars(r_i, C_e_i, C_i_s, camera, *stars_i, min_km, max_km));
  };
}

namespace {

// The ascent's launch geometry: the pad in the inertial frame, the local up, the launch azimuth's horizontal
// direction and the launch-plane normal.
Ascent launch_ascent(const TrajectorySpec& spec, const Trajectory& tr, const Geodetic& site, const Vec3& pad_r_i) {
  Ascent a{spec, tr.gravity, tr.C_e_i0, pad_r_i.normalized(), {}, {}};
  const Vec3 north_e(-std::sin(site.lat_rad) * std::cos(site.lon_rad), -std::sin(site.lat_rad) * std::sin(site.lon_rad),
                     std::cos(site.lat_rad));
  const Vec3 east_e(-std::sin(site.lon_rad), std::cos(site.lon_rad), 0.0);
  const double az = spec.launch_azimuth_deg * kDeg;
  a.horizontal0 = tr.C_e_i0.transpose() * (std::cos(az) * north_e + std::sin(az) * east_e);
  a.horizontal0 = (a.horizontal0 - a.horizontal0.dot(a.up0) * a.up0).normalized();
  a.normal0 = a.up0.cross(a.horizontal0);
  return a;
}

// Newton on (thrust level, burnout elevation) for (range, end altitude), coarse steps, finite-difference Jacobian.
// Returns the iterations taken; throws when no program reaches the targets.
int solve_thrust_program(Ascent& a, const Ascent::State& s0, const Geodetic& site, const TrajectorySpec& spec) {
  a.a0 = 24.0;
  a.elevation_b = 30.0 * kDeg;
  auto residual = [&](double a0, double eb) {
    Ascent b = a;
    b.a0 = a0;
    b.elevation_b = eb;
    const Outcome o = fly(b, s0, site, 0.05, 2.0);
    return Eigen::Vector2d((o.range_m - spec.target_range_km * 1e3) / 1e6,
                           (o.end_alt_m - spec.target_end_altitude_km * 1e3) / 1e5);
  };
  int it = 0;
  for (; it < 40; ++it) {
    const Eigen::Vector2d F = residual(a.a0, a.elevation_b);
    if (F.norm() < 1e-6) break;
    Eigen::Matrix2d J;
    const double da = 1e-3, de = 1e-4;
    J.col(0) = (residual(a.a0 + da, a.elevation_b) - F) / da;
    J.col(1) = (residual(a.a0, a.elevation_b + de) - F) / de;
    // The 2x2 inverse in closed form: a pivoting QR of a fixed 2x2 cost this file 11 s of its 19 s of compile.
    Eigen::Vector2d step = J.inverse() * (-F);
    if (!step.allFinite()) break;  // a singular Jacobian: the test below reports the miss
    step(0) = std::clamp(step(0), -2.0, 2.0);
    step(1) = std::clamp(step(1), -5.0 * kDeg, 5.0 * kDeg);
    a.a0 += step(0);
    a.elevation_b = std::clamp(a.elevation_b + step(1), 1.0 * kDeg, 89.0 * kDeg);
  }
  if (residual(a.a0, a.elevation_b).norm() > 1e-4)
    throw std::invalid_argument(
        "trajectory: no thrust program reaches target_range_km = " + std::to_string(spec.target_range_km) +
        " with target_end_altitude_km = " + std::to_string(spec.target_end_altitude_km) + " at end_s");
  return it;
}

// The truth positions and velocities at the full rate, the specific force at each step's Simpson nodes, and the
// flight's milestones.
std::vector<std::array<Vec3, 3>> integrate_flight(Trajectory& tr, const Ascent& a, const Ascent::State& s0,
                                                  Outcome& o) {
  const TrajectorySpec& spec = tr.spec;
  tr.dt = 1.0 / spec.rate_hz;
  const auto n = static_cast<std::size_t>(std::llround(spec.end_s * spec.rate_hz));
  if (std::abs(static_cast<double>(n) * tr.dt - spec.end_s) > 1e-9 ||
      std::abs(std::round(spec.burnout_s * spec.rate_hz) - spec.burnout_s * spec.rate_hz) > 1e-9)
    throw std::invalid_argument("trajectory: burnout_s and end_s must be whole multiples of 1/rate_hz");
  tr.samples.resize(n + 1);
  tr.increments.resize(n + 1);
  Ascent::State s = s0;
  tr.samples[0].t = 0.0;
  tr.samples[0].r_i = s.r;
  tr.samples[0].v_i = s.v;
  tr.samples[0].powered = true;
  std::vector<std::array<Vec3, 3>> nodes(n + 1);
  for (std::size_t k = 1; k <= n; ++k) {
    const double t0 = static_cast<double>(k - 1) * tr.dt;
    const bool powered = t0 < spec.burnout_s - 1e-9;
    Vec3 f[3];
    s = a.step(t0, s, tr.dt, powered, f);
    nodes[k] = {f[0], f[1], f[2]};
    auto& smp = tr.samples[k];
    smp.t = static_cast<double>(k) * tr.dt;
    smp.r_i = s.r;
    smp.v_i = s.v;
    smp.powered = powered;
    tr.increments[k].powered = powered;
    const double h = a.altitude(smp.t, s.r);
    o.apogee_m = std::max(o.apogee_m, h);
    if (std::abs(smp.t - 100.0) < 0.5 * tr.dt) o.alt100_m = h;
    if (std::abs(smp.t - spec.burnout_s) < 0.5 * tr.dt) {
      o.burnout_alt_m = h;
      o.burnout_speed = s.v.norm();
    }
  }
  return nodes;
}

// The body attitude over the flight: thrust-aligned while powered (x along the thrust, y along the launch-plane
// normal), then slews (about a fixed axis, smooth in time, so the true motion is coning-free) and holds.
struct AttitudeProfile {
  struct Segment {
    double t0, t1;
    Mat3 C_from;
    Vec3 phi_b;  // rotation from C_from to the segment's end, body axes
  };
  const Ascent& ascent;
  double burnout_s;
  std::vector<Segment> segments;

  Mat3 powered(double t) const {
    const Vec3 x = ascent.thrust_direction(t), y = ascent.normal0, z = x.cross(y);
    Mat3 C;
    C << x, y, z;
    return C;
  }
  Mat3 at(double t) const {
    if (t <= burnout_s) return powered(t);
    const Segment* seg = &segments.front();
    for (const auto& sg : segments)
      if (t >= sg.t0) seg = &sg;
    const double x = seg->t1 > seg->t0 ? (t - seg->t0) / (seg->t1 - seg->t0) : 1.0;
    return seg->C_from * dcm_from_rotvec(smoothstep(x) * seg->phi_b);
  }
};

// Each window's sensor pointing: at the limb at the window's tangent height, at the azimuth (from the ground-track
// heading) that the view score prefers within the window's search; the slews between them.
void point_windows(Trajectory& tr, AttitudeProfile& profile, double focal_px, const ViewScore& score) {
  const TrajectorySpec& spec = tr.spec;
  Mat3 C_prev = profile.powered(spec.burnout_s);
  double t_prev = spec.burnout_s;
  for (const auto& w : spec.windows) {
    const double tm = 0.5 * (w.start_s + w.end_s);
    const TruthSample& mid = tr.samples[tr.index(tm)];
    const Mat3 C_e = tr.C_e_i(tm);
    const Vec3 up = mid.r_i.normalized();
    Vec3 north = tr.gravity.pole_i - tr.gravity.pole_i.dot(up) * up;
    north.normalize();
    const Vec3 east = north.cross(up);
    const Vec3 v_rel = mid.v_i - wgs84::kOmegaIe * tr.gravity.pole_i.cross(mid.r_i);
    const double heading = std::atan2(v_rel.dot(east), v_rel.dot(north));
    // limb_pointing dips on a sphere of the local radius below the vehicle: correct its aim on the ellipsoid.
    const double h_target = w.tangent_height_km * 1e3;
    auto pointing = [&](double azimuth) {
      double h_aim = h_target;
      Quat q;
      for (int i = 0; i < 6; ++i) {
        q = limb_pointing(mid.r_i, C_e, azimuth, h_aim, w.limb_offset_px, focal_px);
        const double alpha = std::atan(w.limb_offset_px / focal_px);
        const Vec3 u_ref = q * Vec3(0.0, std::sin(alpha), std::cos(alpha));  // the ray that should graze h_target
        h_aim += h_target - tangent_point(mid.r_i, u_ref, C_e).height_m;
      }
      return q;
    };
    double az_deg = w.azimuth_deg;
    if (w.azimuth_search_deg > 0.0 && score) {
      // The best-scored view; ties go to the azimuth nearest the nominal one. The candidates are scored on every
      // core (each traces the catalogue's grazing stars), then compared in that order.
      std::vector<double> candidates;
      for (double d = 0.0; d <= w.azimuth_search_deg + 1e-9; d += 2.0)
        for (double sgn : {1.0, -1.0}) candidates.push_back(w.azimuth_deg + sgn * d);
      std::vector<double> values(candidates.size());
      parallel_for(static_cast<int>(candidates.size()), 0, [&](int, int i) {
        const double az = candidates[static_cast<std::size_t>(i)];
        values[static_cast<std::size_t>(i)] = score(mid.r_i, C_e, pointing(heading + az * kDeg).toRotationMatrix());
      });
      double best = -std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < candidates.size(); ++i)
        if (values[i] > best) best = values[i], az_deg = candidates[i];
    }
    tr.window_azimuth_deg.push_back(az_deg);
    const Quat q_i_s = pointing(heading + az_deg * kDeg);
    tr.window_q_i_s.push_back(q_i_s);
    const Mat3 C_w = q_i_s.toRotationMatrix() * tr.C_b_s.transpose();
    const double slew_end = std::min(w.start_s, t_prev + spec.max_slew_s);
    profile.segments.push_back({t_prev, slew_end, C_prev, rotvec_from_dcm(C_prev.transpose() * C_w)});
    profile.segments.push_back({slew_end, spec.end_s + 1.0, C_w, Vec3::Zero()});
    C_prev = C_w;
    t_prev = w.end_s;
  }
  if (spec.windows.empty()) profile.segments.push_back({spec.burnout_s, spec.end_s + 1.0, C_prev, Vec3::Zero()});
}

// Attitudes, rates, IMU increments (Simpson's rule on f_b = C_b_i f_i) and specific forces of every sample.
void fill_attitude(Trajectory& tr, const AttitudeProfile& profile, const std::vector<std::array<Vec3, 3>>& nodes) {
  const std::size_t n = tr.samples.size() - 1;
  std::vector<Mat3> C(n + 1);
  for (std::size_t k = 0; k <= n; ++k) C[k] = profile.at(tr.samples[k].t);
  for (std::size_t k = 0; k <= n; ++k) {
    auto& smp = tr.samples[k];
    smp.q_i_b = quat_from_dcm(C[k]);
    const std::size_t k0 = k == 0 ? 0 : k - 1, k1 = std::min(k + 1, n);
    smp.w_ib_b = rotvec_from_dcm(C[k0].transpose() * C[k1]) / (static_cast<double>(k1 - k0) * tr.dt);
    if (k == 0) continue;
    auto& inc = tr.increments[k];
    inc.dtheta_b = rotvec_from_dcm(C[k - 1].transpose() * C[k]);
    const Mat3 C_mid = profile.at(tr.samples[k].t - 0.5 * tr.dt);
    inc.dv_b =
        tr.dt / 6.0 *
        (C[k - 1].transpose() * nodes[k][0] + 4.0 * C_mid.transpose() * nodes[k][1] + C[k].transpose() * nodes[k][2]);
    smp.f_ib_b = C[k].transpose() * nodes[k][2];
  }
  tr.samples[0].f_ib_b = C[0].transpose() * nodes[1][0];
}

}  // namespace

Trajectory generate_trajectory(const TrajectorySpec& spec, const CameraModel& camera, const ViewScore& score) {
  check_spec(spec);
  Trajectory tr;
  tr.spec = spec;
  tr.launch = Epoch::parse_utc(spec.launch_utc);
  tr.C_e_i0 = starfix::C_e_i(tr.launch);
  tr.gravity.pole_i = tr.C_e_i0.transpose() * Vec3::UnitZ();
  tr.C_b_s = dcm_from_euler321(spec.mounting_b_s);

  const Geodetic site{spec.lat_deg * kDeg, spec.lon_deg * kDeg, spec.height_m};
  const InertialState pad = inertial_state_of_fixed_point(ecef_from_geodetic(site), tr.launch);
  Ascent a = launch_ascent(spec, tr, site, pad.r_i);
  const Ascent::State s0{pad.r_i, pad.v_i};
  const int iterations = solve_thrust_program(a, s0, site, spec);

  Outcome o;
  const std::vector<std::array<Vec3, 3>> nodes = integrate_flight(tr, a, s0, o);
  const Geodetic end = geodetic_from_ecef(tr.C_e_i(spec.end_s) * tr.samples.back().r_i);
  tr.burnout = {a.a0,
                a.elevation_b / kDeg,
                ground_range_m(site, end) / 1e3,
                end.h_m / 1e3,
                o.apogee_m / 1e3,
                o.alt100_m / 1e3,
                o.burnout_alt_m / 1e3,
                o.burnout_speed,
                iterations};

  AttitudeProfile profile{a, spec.burnout_s, {}};
  point_windows(tr, profile, camera.focal_px(), score);
  fill_attitude(tr, profile, nodes);
  return tr;
}

}  // namespace starfix::nav
