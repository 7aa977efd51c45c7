#include "starfix/sim/monte_carlo.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <variant>

#include "starfix/catalog/apparent.hpp"
#include "starfix/catalog/io.hpp"
#include "starfix/core/csv.hpp"
#include "starfix/core/linalg.hpp"
#include "starfix/core/text_file.hpp"
#include "starfix/core/units.hpp"
#include "starfix/nav/information_filter.hpp"
#include "starfix/nav/simulated_sensor.hpp"
#include "starfix/render/psf.hpp"
#include "starfix/starid/crlb.hpp"

namespace starfix::sim {
namespace {}

std::vector<std::pair<nav::Case, bool>> table_rows(const std::string& case_name, const std::string& constraint) {
  const std::vector<nav::Case> cases = case_name == "all"
                                           ? std::vector<nav::Case>{nav::Case::sins, nav::Case::cns, nav::Case::rcns}
                                           : std::vector<nav::Case>{nav::case_from_string(case_name)};
  const std::vector<bool> constraints =
      constraint == "both" ? std::vector<bool>{false, true} : std::vector<bool>{constraint == "on"};
  std::vector<std::pair<nav::Case, bool>> out;
  for (auto c : cases)
    for (bool b : constraints) out.emplace_back(c, b);
  return out;
}

std::optional<PaperRow> paper_row(nav::Case c, bool constraint) {
  using nav::Case;
  if (c == Case::sins) return constraint ? PaperRow{1712.02, 1.1354, 39.562} : PaperRow{3148.73, 3.7982, 39.562};
  if (c == Case::cns) return constraint ? PaperRow{542.10, 0.6598, 0.46} : PaperRow{2697.00, 3.6806, 0.4596};
  if (c == Case::rcns) return constraint ? PaperRow{58.98, 0.05, 0.47} : PaperRow{81.05, 0.16, 0.47};
  return std::nullopt;
}

CatalogueDirections catalogue_directions(const std::string& catalog_path, const Epoch& epoch, double mag_limit) {
  const catalog::Catalog cat = catalog::filter_by_magnitude(catalog::read_catalog_fits(catalog_path), mag_limit);
  const catalog::ApparentPlace ap(epoch);
  auto u = std::make_shared<std::vector<Vec3>>();
  auto v = std::make_shared<std::vector<double>>();
  for (const auto& s : cat.stars) {
    u->push_back(ap.astrometric(catalog::star_motion(s)));
    v->push_back(s.vmag);
  }
  return {u, v};
}

std::function<double(double, double, double)> refraction_centroid_sigma(const SensorConfig& sensor,
                                                                        const EarthRadiance& radiance) {
  const double focal_px = CameraModel(sensor.camera).focal_px();
  const EarthSignal earth = earth_signal(sensor, focal_px, radiance);
  return [sensor, focal_px, earth](double vmag, double attenuation, double apparent_height_m) {
    starid::CrlbInput in;
    in.flux_e = render::electrons_from_vmag(sensor, vmag) * attenuation;
    in.background_e =
        sensor.detector.dark_current_e_s * sensor.detector.exposure_s + earth.at_height(apparent_height_m);
    in.read_noise_e = sensor.detector.read_noise_e;
    in.psf_sigma_px = sensor.optics.psf_sigma_px;
    return starid::crlb_x_mortensen(in) / focal_px;
  };
}

nav::ViewScore refraction_information_score(const CatalogueDirections& stars, const config::Scenario& sc,
                                            const SensorConfig& sensor) {
  auto atmosphere = RefractionTable::us76();
  const auto sigma = refraction_centroid_sigma(sensor);
  const double fov_deg = CameraModel(sensor.camera).fov_x_rad() * 180.0 / std::numbers::pi;
  const double min_km = sc.nav.filter.refraction_min_km, max_km = sc.nav.filter.refraction_max_km;
  const double b_m = RefractionFitModel{}.b_km * 1e3;
  return [stars, atmosphere, sigma, fov_deg, min_km, max_km, b_m](const Vec3& r_i, const Mat3& C_e_i,
                                                                  const Mat3& C_i_s) {
    double information = 0.0;
    for (const nav::GrazingStar& g : nav::grazing_stars_in_view(r_i, C_e_i, C_i_s, fov_deg, *stars.u_i,
                                                                stars.vmag.get(), *atmosphere, min_km, max_km)) {
      const double L = tangent_point(r_i, g.refracted.u_obs_i, C_e_i).s_m;
      const double f_prime = L + b_m / g.refracted.bending_rad;
      information += 1.0 / std::pow(f_prime * sigma(g.vmag, g.refracted.attenuation, g.refracted.apparent_height_m), 2);
    }
    return information;
  };
}

std::string window_summary(const nav::Trajectory& truth) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(0) << "windows (start s: azimuth deg from the heading):";
  for (std::size_t w = 0; w < truth.window_azimuth_deg.size(); ++w)
    os << (w ? ", " : " ") << truth.spec.windows[w].start_s << ": " << std::showpos << truth.window_azimuth_deg[w]
       << std::noshowpos;
  return os.str();
}

nav::SourceFactory simulated_sensor_factory(const nav::Trajectory& truth, const CatalogueDirections& stars,
                                            const config::Scenario& sc, const SensorConfig& sensor) {
  nav::SimulatedSensorConfig cfg = sc.simulated;
  if (sc.refraction_noise_crlb) {
    cfg.refraction_sigma = refraction_centroid_sigma(sensor);
    // The images' window-common refraction error, so that simulated and image rows see the same error structure.
    cfg.correlated_refraction_fraction = sc.correlated_refraction_fraction;
  }
  auto atmosphere = RefractionTable::us76();
  const nav::Trajectory* tr = &truth;
  auto cache = std::make_shared<nav::GrazingStarCache>();
  return [tr, stars, atmosphere, cfg, cache](std::uint64_t seed) -> nav::StarSensorSource {
    auto sim =
        std::make_shared<nav::SimulatedStarSensor>(*tr, stars.u_i, atmosphere, cfg, seed ^ 0x5eed, stars.vmag, cache);
    return [sim](const nav::TruthSample& t, const nav::NavSolution& n, std::size_t w) { return (*sim)(t, n, w); };
  };
}

std::pair<double, double> nees_interval(int dof, int trials) {
  const int k = dof * trials;
  return {nav::chi2_quantile(0.025, k) / trials, nav::chi2_quantile(0.975, k) / trials};
}

namespace {
double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}
std::string constraint_name(bool c) {
  return c ? "on" : "off";
}
std::string row_name(nav::Case c, bool constraint) {
  static const char* names[] = {"SINS", "SINS/CNS", "SINS/RCNS"};
  return std::string(constraint ? "constrained " : "") + names[static_cast<int>(c)];
}
}  // namespace

std::vector<SummaryField> summary_fields(const SummaryRow& r) {
  const auto& m = r.mc;
  const auto p = paper_row(m.c, m.constraint);
  const auto [lo, hi] = nees_interval(nav::kNavStates, std::max(1, m.trials));
  // An empty row (for the header alone) has no series.
  const auto last = [](const std::vector<double>& v) { return v.empty() ? std::nan("") : v.back(); };
  return {{"mode", r.mode},
          {"case", nav::to_string(m.c)},
          {"constraint", constraint_name(m.constraint)},
          {"trials", m.trials},
          {"pos_rmse_m", last(m.pos_rmse_m)},
          {"vel_rmse_mps", last(m.vel_rmse_mps)},
          {"att_rmse_arcsec", last(m.att_rmse_rad) / kArcsec},
          {"pos_3sigma_m", last(m.pos_sigma3_m)},
          {"vel_3sigma_mps", last(m.vel_sigma3_mps)},
          {"att_3sigma_arcsec", last(m.att_sigma3_rad) / kArcsec},
          {"nees_mean", mean(m.nees_final)},
          {"nees_lo95", lo},
          {"nees_hi95", hi},
          {"consistent_fraction", m.consistent_fraction},
          {"component_within_fraction", m.component_within_fraction},
          {"constraint_fused", m.constraint_counts.fused},
          {"constraint_rejected", m.constraint_counts.rejected},
          {"attitude_fused", m.attitude_counts.fused},
          {"attitude_rejected", m.attitude_counts.rejected},
          {"refraction_fused", m.refraction_counts.fused},
          {"refraction_rejected", m.refraction_counts.rejected},
          {"frames_failed", m.frames_failed},
          {"paper_pos_m", p->pos_m},
          {"paper_vel_mps", p->vel_mps},
          {"paper_att_arcsec", p->att_arcsec},
          {"twin_consistent_fraction", m.twin_consistent_fraction},
          {"twin_nees_mean", m.twin_nees_mean},
          {"expected_consistent_fraction", m.expected_consistent_fraction},
          {"seconds", m.seconds}};
}

std::string summary_csv(const std::vector<SummaryRow>& rows) {
  std::ostringstream os;
  const std::vector<SummaryField> names = summary_fields(rows.empty() ? SummaryRow{"simulated", {}} : rows.front());
  for (std::size_t k = 0; k < names.size(); ++k) os << (k ? "," : "") << names[k].name;
  os << '\n' << std::setprecision(6);
  for (const auto& r : rows) {
    const std::vector<SummaryField> fields = summary_fields(r);
    for (std::size_t k = 0; k < fields.size(); ++k) {
      if (k) os << ',';
      std::visit([&](const auto& v) { os << v; }, fields[k].value);
    }
    os << '\n';
  }
  return os.str();
}

std::vector<SeriesColumn> series_columns(const nav::MonteCarloResult& mc) {
  auto arcsec = [](std::vector<double> v) {
    for (double& x : v) x /= kArcsec;
    return v;
  };
  return {{"t_s", mc.t},
          {"pos_rmse_m", mc.pos_rmse_m},
          {"pos_3sigma_m", mc.pos_sigma3_m},
          {"vel_rmse_mps", mc.vel_rmse_mps},
          {"vel_3sigma_mps", mc.vel_sigma3_mps},
          {"att_rmse_arcsec", arcsec(mc.att_rmse_rad)},
          {"att_3sigma_arcsec", arcsec(mc.att_sigma3_rad)}};
}

std::vector<SeriesColumn> final_columns(const nav::MonteCarloResult& mc) {
  namespace ix = nav::ix;
  std::vector<SeriesColumn> cols = {
      {"trial", {}},
      {"pos_err_m", {}},
      {"vel_err_mps", {}},
      {"att_err_arcsec", {}},
      {"pos_sigma_m", {}},
      {"vel_sigma_mps", {}},
      {"att_sigma_arcsec", {}},
      {"nees_final", mc.nees_final},
      // The error's components (inertial axes): their mean over trials is a bias the norms cannot show.
      {"drx_m", {}},
      {"dry_m", {}},
      {"drz_m", {}},
      {"dvx_mps", {}},
      {"dvy_mps", {}},
      {"dvz_mps", {}}};
  for (std::size_t i = 0; i < mc.error_final.size(); ++i) {
    const nav::StateVec& e = mc.error_final[i];
    const nav::StateVec& s = mc.sigma_final[i];
    const double values[] = {static_cast<double>(i),
                             e.segment<3>(ix::r).norm(),
                             e.segment<3>(ix::v).norm(),
                             e.segment<3>(ix::th).norm() / kArcsec,
                             s.segment<3>(ix::r).norm(),
                             s.segment<3>(ix::v).norm(),
                             s.segment<3>(ix::th).norm() / kArcsec};
    for (std::size_t c = 0; c < std::size(values); ++c) cols[c].values.push_back(values[c]);
    constexpr std::size_t kDr = 8, kDv = 11;  // the columns drx_m and dvx_mps
    for (int j = 0; j < 3; ++j) {
      cols[kDr + j].values.push_back(e(ix::r + j));
      cols[kDv + j].values.push_back(e(ix::v + j));
    }
  }
  return cols;
}

std::string summary_table(const std::vector<SummaryRow>& rows) {
  bool twin = false;
  for (const auto& r : rows) twin |= !std::isnan(r.mc.twin_consistent_fraction);
  std::ostringstream os;
  os << "| mode | case | trials | position (m) | paper | velocity (m/s) | paper | attitude (\") | paper | "
        "mean NEES (95 % interval) | trials within 3 sigma | checks within 3 sigma |"
     << (twin ? " linear twin: trials within 3 sigma | exactly consistent filter: expected share | linear twin: mean "
                "NEES |"
              : "")
     << "\n|---|---|---|---|---|---|---|---|---|---|---|---|" << (twin ? "---|---|---|" : "") << "\n";
  for (const auto& r : rows) {
    const auto& m = r.mc;
    const auto p = paper_row(m.c, m.constraint);
    const auto [lo, hi] = nees_interval(nav::kNavStates, m.trials);
    os << std::fixed << "| " << r.mode << " | " << row_name(m.c, m.constraint) << " | " << m.trials << " | "
       << std::setprecision(1) << m.pos_rmse_m.back() << " | " << p->pos_m << " | " << std::setprecision(3)
       << m.vel_rmse_mps.back() << " | " << p->vel_mps << " | " << std::setprecision(2)
       << m.att_rmse_rad.back() / kArcsec << " | " << p->att_arcsec << " | " << std::setprecision(2)
       << mean(m.nees_final) << " (" << lo << "-" << hi << ") | " << std::setprecision(0)
       << 100.0 * m.consistent_fraction << " % | " << std::setprecision(2) << 100.0 * m.component_within_fraction
       << " % |";
    if (twin)
      os << ' ' << std::setprecision(0) << 100.0 * m.twin_consistent_fraction << " % | " << std::setprecision(1)
         << 100.0 * m.expected_consistent_fraction << " % | " << std::setprecision(2) << m.twin_nees_mean << " |";
    os << "\n";
  }
  return os.str();
}

void write_series(const std::string& dir, const std::string& stem, const nav::MonteCarloResult& mc) {
  std::ostringstream ts;
  const std::vector<SeriesColumn> columns = series_columns(mc);
  for (std::size_t c = 0; c < columns.size(); ++c) ts << (c ? "," : "") << columns[c].name;
  ts << '\n' << std::setprecision(7);
  for (std::size_t j = 0; j < mc.t.size(); ++j) {
    for (std::size_t c = 0; c < columns.size(); ++c) ts << (c ? "," : "") << columns[c].values[j];
    ts << '\n';
  }
  write_text_atomic(dir + "/timeseries_" + stem + ".csv", ts.str());
  std::ostringstream fin;
  const std::vector<SeriesColumn> finals = final_columns(mc);
  for (std::size_t c = 0; c < finals.size(); ++c) fin << (c ? "," : "") << finals[c].name;
  fin << '\n' << std::setprecision(7);
  for (std::size_t i = 0; i < finals.front().values.size(); ++i) {
    for (std::size_t c = 0; c < finals.size(); ++c) fin << (c ? "," : "") << finals[c].values[i];
    fin << '\n';
  }
  write_text_atomic(dir + "/final_" + stem + ".csv", fin.str());
  // Which components leave 3 sigma: the trials in which each one does so at least once.
  std::ostringstream co;
  co << "component,trials_outside_3sigma,trials\n";
  static const char* blocks[] = {"dr", "dv", "th", "bg", "ba"};
  for (int j = 0; j < nav::kNavStates; ++j)
    co << blocks[j / 3] << "xyz"[j % 3] << ',' << mc.trials_outside_by_component[j] << ',' << mc.trials << '\n';
  write_text_atomic(dir + "/consistency_" + stem + ".csv", co.str());
  if (mc.examples.empty()) return;
  const nav::TrialResult& r = mc.examples.front();
  std::ostringstream tr;
  tr << "t_s";
  for (const char* q : {"dr", "dv", "th"})
    for (const char* a : {"x", "y", "z"}) tr << ',' << q << a;
  for (const char* q : {"dr", "dv", "th"})
    for (const char* a : {"x", "y", "z"}) tr << ",sigma_" << q << a;
  tr << "\n" << std::setprecision(7);
  for (std::size_t j = 0; j < r.t.size(); ++j) {
    tr << r.t[j];
    for (int i = 0; i < 9; ++i) tr << ',' << r.error[j](i) / (i >= 6 ? kArcsec : 1.0);
    for (int i = 0; i < 9; ++i) tr << ',' << r.sigma[j](i) / (i >= 6 ? kArcsec : 1.0);
    tr << '\n';
  }
  write_text_atomic(dir + "/trial0_" + stem + ".csv", tr.str());
}

void write_truth_csv(const std::string& path, const nav::Trajectory& truth, double rate_hz) {
  std::string text =
      "t_s,rx_m,ry_m,rz_m,vx_mps,vy_mps,vz_mps,qw,qx,qy,qz,wx_rad_s,wy_rad_s,wz_rad_s,fx_mps2,fy_mps2,fz_mps2,"
      "powered\n";
  const auto every = static_cast<std::size_t>(std::max(1.0, std::round(1.0 / (rate_hz * truth.dt))));
  for (std::size_t k = 0; k < truth.samples.size(); k += every) {
    const auto& s = truth.samples[k];
    for (const double x :
         {s.t, s.r_i.x(), s.r_i.y(), s.r_i.z(), s.v_i.x(), s.v_i.y(), s.v_i.z(), s.q_i_b.w(), s.q_i_b.x(), s.q_i_b.y(),
          s.q_i_b.z(), s.w_ib_b.x(), s.w_ib_b.y(), s.w_ib_b.z(), s.f_ib_b.x(), s.f_ib_b.y(), s.f_ib_b.z()}) {
      append_number(text, x, 12);
      text += ',';
    }
    text += s.powered ? "1\n" : "0\n";
  }
  write_text_atomic(path, text);
}

Calibration calibrate_initial_errors(const nav::Trajectory& truth, const nav::NavConfig& cfg) {
  // The inertial-only filters' final covariance is deterministic and, with no measurement (or only the constraint,
  // whose information does not depend on the state), linear in the initial variances: run them with one initial
  // variance at a time. Targets: the paper's two inertial-only rows (stand-alone SINS with and without the
  // constraint), five numbers. Row 1 alone leaves sigma_r0 against sigma_theta0 free within its tolerance.
  auto final_sq = [&](double pos, double att) {
    nav::NavConfig c = cfg;
    c.initial = {pos, cfg.initial.velocity_mps, att};
    Eigen::Matrix<double, 5, 1> out;
    for (bool constraint : {false, true}) {
      const nav::TrialResult r = nav::run_trial(truth, c, nav::Case::sins, constraint, 1, {});
      const nav::StateVec& s = r.sigma.back();
      const int o = constraint ? 3 : 0;
      out(o) = s.segment<3>(nav::ix::r).squaredNorm();
      out(o + 1) = s.segment<3>(nav::ix::v).squaredNorm();
      if (!constraint) out(2) = s.segment<3>(nav::ix::th).squaredNorm() / (kArcsec * kArcsec);
    }
    return out;
  };
  const double tiny_p = 1e-3, tiny_a = 1e-3, unit_p = 100.0, unit_a = 10.0;
  const Eigen::Matrix<double, 5, 1> base = final_sq(tiny_p, tiny_a);
  Eigen::Matrix<double, 5, 2> A;
  A.col(0) = (final_sq(unit_p, tiny_a) - base) / (unit_p * unit_p);
  A.col(1) = (final_sq(tiny_p, unit_a) - base) / (unit_a * unit_a);
  const PaperRow p1 = *paper_row(nav::Case::sins, false), p2 = *paper_row(nav::Case::sins, true);
  Eigen::Matrix<double, 5, 1> target;
  target << p1.pos_m * p1.pos_m, p1.vel_mps * p1.vel_mps, p1.att_arcsec * p1.att_arcsec, p2.pos_m * p2.pos_m,
      p2.vel_mps * p2.vel_mps;
  // Relative residuals (each squared RMSE over its target), so that metres do not outweigh arcseconds; non-negative
  // least squares over two variables: the better of the unconstrained solution and each single-variable one.
  const Eigen::Matrix<double, 5, 1> w = target.cwiseInverse();
  const Eigen::Matrix<double, 5, 2> Aw = w.asDiagonal() * A;
  const Eigen::Matrix<double, 5, 1> bw = w.asDiagonal() * (target - base);
  Eigen::Vector2d best = Eigen::Vector2d::Zero();
  double best_cost = bw.squaredNorm();
  auto consider = [&](const Eigen::Vector2d& x) {
    const double cost = (Aw * x - bw).squaredNorm();
    if ((x.array() >= 0.0).all() && cost < best_cost) {
      best = x;
      best_cost = cost;
    }
  };
  // The normal equations (two well-scaled unknowns) through core's one symmetric solve, not a fixed-size QR's.
  consider(solve_symmetric(Aw.transpose() * Aw, Aw.transpose() * bw));
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d x = Eigen::Vector2d::Zero();
    x(j) = Aw.col(j).dot(bw) / Aw.col(j).squaredNorm();
    consider(x);
  }
  Calibration cal;
  cal.initial = {std::max(std::sqrt(best(0)), tiny_p), cfg.initial.velocity_mps, std::max(std::sqrt(best(1)), tiny_a)};
  const Eigen::Matrix<double, 5, 1> got = final_sq(cal.initial.position_m, cal.initial.attitude_arcsec);
  cal.pos_m = std::sqrt(got(0));
  cal.vel_mps = std::sqrt(got(1));
  cal.att_arcsec = std::sqrt(got(2));
  cal.constrained_pos_m = std::sqrt(got(3));
  cal.constrained_vel_mps = std::sqrt(got(4));
  return cal;
}

}  // namespace starfix::sim
