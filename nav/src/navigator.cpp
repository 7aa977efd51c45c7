#include "starfix/nav/navigator.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>

#include "starfix/core/parallel.hpp"
#include "starfix/core/units.hpp"
#include "starfix/nav/information_filter.hpp"
#include "starfix/nav/linear_twin.hpp"
#include "starfix/nav/measurements.hpp"

namespace starfix::nav {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::size_t steps_of(double seconds, double dt, const char* what) {
  const double n = seconds / dt;
  if (!(n >= 1.0) || std::abs(n - std::round(n)) > 1e-6)
    throw std::invalid_argument(std::string("nav: ") + what + " must be a whole multiple of the IMU interval");
  return static_cast<std::size_t>(std::llround(n));
}

}  // namespace

std::string to_string(Case c) {
  switch (c) {
    case Case::sins:
      return "sins";
    case Case::cns:
      return "cns";
    case Case::rcns:
      return "rcns";
  }
  return "?";
}

Case case_from_string(const std::string& s) {
  if (s == "sins") return Case::sins;
  if (s == "cns") return Case::cns;
  if (s == "rcns") return Case::rcns;
  throw std::invalid_argument("unknown case '" + s + "' (expected sins, cns or rcns)");
}

std::uint64_t trial_seed(std::uint64_t seed, std::uint64_t trial) {
  return splitmix64(splitmix64(seed) ^ (trial + 1) * 0xd1342543de82ef95ULL);
}

int frames_in_band(double h_m, double h_rate_mps, double t_s, double t0_s, double rate_hz, int n, double lo_m,
                   double hi_m) {
  int frames = 0;
  for (int j = 0; j < n; ++j) {
    const double h = h_m + h_rate_mps * (t0_s + j / rate_hz - t_s);
    frames += h >= lo_m && h <= hi_m ? 1 : 0;
  }
  return std::max(frames, 1);
}

TrialResult run_trial(const Trajectory& truth, const NavConfig& cfg, Case c, bool constraint, std::uint64_t seed,
                      const StarSensorSource& source) {
  const double dt = truth.dt;
  const FilterConfig& fc = cfg.filter;
  const std::size_t filter_steps = steps_of(fc.step_s, dt, "filter.step_s");
  const std::size_t output_steps = steps_of(fc.output_interval_s, dt, "filter.output_interval_s");
  const std::size_t star_steps = steps_of(1.0 / cfg.star_rate_hz, dt, "1 / star_rate_hz");
  const std::size_t constraint_steps = steps_of(fc.constraint_interval_s, dt, "filter.constraint_interval_s");
  if (star_steps % filter_steps || constraint_steps % filter_steps)
    throw std::invalid_argument("nav: star and constraint intervals must be multiples of filter.step_s");

  ImuSimulator imu(cfg.imu, dt, splitmix64(seed ^ 0x1111));
  std::mt19937_64 rng(splitmix64(seed ^ 0x2222));
  std::normal_distribution<double> normal;
  auto draw = [&](double sigma) { return Vec3(sigma * normal(rng), sigma * normal(rng), sigma * normal(rng)); };

  // Initial errors drawn from the filter's own P0 (so NEES tests the filter, not a mismatch of P0).
  const InitialErrors& ie = cfg.initial;
  const TruthSample& s0 = truth.samples.front();
  NavSolution nav0;
  nav0.r_i = s0.r_i + draw(ie.position_m);
  nav0.v_i = s0.v_i + draw(ie.velocity_mps);
  nav0.C_i_b = dcm_from_rotvec(-draw(ie.attitude_arcsec * kArcsec)) * s0.q_i_b.toRotationMatrix();
  StateVec sigma0;
  sigma0 << Vec3::Constant(ie.position_m), Vec3::Constant(ie.velocity_mps),
      Vec3::Constant(ie.attitude_arcsec * kArcsec), Vec3::Constant(cfg.imu.gyro_bias()),
      Vec3::Constant(cfg.imu.accel_bias()), fc.refraction_bias_sigma_m;
  const StateMat P0 = sigma0.array().square().matrix().asDiagonal();
  InformationFilter filter(P0, sigma0);
  std::optional<LinearTwin> twin;
  if (cfg.linear_twin) twin.emplace(P0, sigma0, splitmix64(seed ^ 0x7777));
  // Every fused measurement goes to the twin too, with the same H and R.
  auto fuse = [&](const Eigen::MatrixXd& H, const Eigen::MatrixXd& R, const Eigen::VectorXd& z, double gate) {
    const auto g = filter.add(H, R, z, gate);
    if (g.accepted && twin) twin->add(H, R);
    return g;
  };
  auto update = [&](NavSolution& nav) {
    apply_feedback(nav, filter.update_and_reset());
    if (twin) twin->update();
  };
  Sins sins(truth.gravity, nav0, dt);

  Eigen::Matrix<double, 6, 1> q;
  q << Vec3::Constant(std::pow(cfg.imu.arw(), 2)), Vec3::Constant(std::pow(cfg.imu.vrw(), 2));
  const double gate1 = fc.gate_probability > 0.0 ? chi2_quantile(fc.gate_probability, 1) : 0.0;
  const double gate3 = fc.gate_probability > 0.0 ? chi2_quantile(fc.gate_probability, 3) : 0.0;
  std::unique_ptr<HeightModel> height_model;
  if (fc.raytraced_refraction_model)
    height_model = std::make_unique<RayTracedHeightModel>(std::make_shared<const RefractionTable>());
  else
    height_model = std::make_unique<FittedHeightModel>();

  const ConstraintNoise constraint_noise{cfg.imu.vrw(), fc.constraint_interval_s, fc.constraint_extra_sigma_ug};
  RefractionSettings refraction_settings;
  refraction_settings.min_height_m = fc.refraction_min_km * 1e3;
  refraction_settings.max_height_m = fc.refraction_max_km * 1e3;
  refraction_settings.model_sigma_m = fc.refraction_model_sigma_m;
  refraction_settings.bias_state = fc.refraction_bias_state;

  // Window bookkeeping: star epochs and the window ends (where consistency is checked).
  const auto& windows = truth.spec.windows;
  std::vector<std::size_t> win_start, win_end;
  for (const auto& w : windows) {
    win_start.push_back(truth.index(w.start_s));
    win_end.push_back(truth.index(w.end_s));
  }

  TrialResult res;
  // NEES at each window end and at the end; the 3-sigma checks (the consistency test) at the window ends.
  auto record_consistency = [&](const StateVec& e, bool window_end) {
    // The marginal covariance of the states with a truth (the refraction bias has none).
    const StateMat P = filter.covariance();
    const Eigen::Matrix<double, kNavStates, 1> en = e.head<kNavStates>(), s = sigma0.head<kNavStates>();
    const Eigen::Matrix<double, kNavStates, kNavStates> Pn =
        s.cwiseInverse().asDiagonal() * P.topLeftCorner<kNavStates, kNavStates>() * s.cwiseInverse().asDiagonal();
    const Eigen::Matrix<double, kNavStates, 1> es = en.cwiseQuotient(s);
    res.nees_window_end.push_back(es.dot(Pn.ldlt().solve(es)));
    const auto sd = P.diagonal().head<kNavStates>().cwiseSqrt();
    auto outside_3sigma = [&sd](const StateVec& err) {
      std::uint32_t mask = 0;
      for (int j = 0; j < kNavStates; ++j)
        if (std::abs(err(j)) > 3.0 * sd(j)) mask |= 1u << j;
      return mask;
    };
    if (window_end) res.outside_3sigma_window_end.push_back(outside_3sigma(e));
    if (twin) {
      const StateVec et = twin->error();
      if (window_end) {
        res.twin_outside_3sigma_window_end.push_back(outside_3sigma(et));
        twin->mark_check();
      }
      const Eigen::Matrix<double, kNavStates, 1> ets = et.head<kNavStates>().cwiseQuotient(s);
      res.twin_nees_final = ets.dot(Pn.ldlt().solve(ets));
    }
  };
  auto error_now = [&](std::size_t k) {
    const TruthSample& s = truth.samples[k];
    return navigation_error(sins.solution(), s.r_i, s.v_i, s.q_i_b.toRotationMatrix(), imu.errors().b_g,
                            imu.errors().b_a);
  };

  Vec3 f_sum = Vec3::Zero();
  Vec3 constraint_dv = Vec3::Zero();
  std::size_t constraint_n = 0;
  const std::size_t n = truth.samples.size() - 1;
  std::size_t window = 0;
  for (std::size_t k = 1; k <= n; ++k) {
    const ImuIncrement raw = imu.measure(truth.increments[k]);
    const bool free_flight = !truth.increments[k].powered;
    const bool integrate = !(constraint && free_flight);
    sins.step(raw, integrate);
    f_sum += sins.f_i();
    if (constraint && free_flight) {
      constraint_dv += raw.dv_b;
      ++constraint_n;
    } else {
      constraint_dv.setZero();
      constraint_n = 0;
    }

    if (k % filter_steps == 0) {
      NavSolution& nav = sins.solution();
      const Vec3 f_i = f_sum / static_cast<double>(filter_steps);
      f_sum.setZero();
      const Discrete d =
          discretize(error_dynamics(nav, f_i, integrate, truth.gravity), noise_input(nav, integrate), q, fc.step_s);
      filter.predict(d.Phi, d.Qd);
      if (twin) twin->predict(d);

      // The virtual observation: in free flight the accelerometer must read zero, so its mean output is its bias.
      if (constraint_n == constraint_steps) {
        const Measurement m = constraint_measurement(nav, constraint_dv, constraint_n, dt, constraint_noise);
        const auto g = fuse(m.H, m.R, m.z, gate3);
        ++(g.accepted ? res.constraint.fused : res.constraint.rejected);
        constraint_dv.setZero();
        constraint_n = 0;
      }

      while (window < windows.size() && k > win_end[window]) ++window;
      const bool in_window = window < windows.size() && k >= win_start[window] && k <= win_end[window];
      if (c != Case::sins && in_window && (k - win_start[window]) % star_steps == 0) {
        const std::optional<StarEpoch> ep = source(truth.samples[k], nav, window);
        if (!ep) {
          ++res.frames_failed;
        } else {
          if (ep->attitude_valid) {
            const Measurement m = attitude_measurement(nav, ep->q_i_s, ep->cov_s, truth.C_b_s);
            const auto g = fuse(m.H, m.R, m.z, gate3);
            ++(g.accepted ? res.attitude.fused : res.attitude.rejected);
          }
          if (c == Case::rcns) {
            // The refraction stars are formed with the SINS attitude (lever arm L ~ 3000 km): fuse what is pending
            // (this frame's attitude) first, so they are linearised about an attitude known to ~0.3" rather than the
            // ~10" of a window's start (R itself is 5-300"). Sequential updates of independent measurements equal
            // the joint one.
            if (filter.pending()) update(nav);
            const Mat3 C_e = truth.C_e_i(truth.samples[k].t);
            RefractionSettings rs = refraction_settings;
            rs.frames_in_window = [&](double h_m, double h_rate_mps) {
              return frames_in_band(h_m, h_rate_mps, truth.samples[k].t, truth.samples[win_start[window]].t,
                                    cfg.star_rate_hz,
                                    static_cast<int>((win_end[window] - win_start[window]) / star_steps) + 1,
                                    fc.refraction_min_km * 1e3, fc.refraction_max_km * 1e3);
            };
            for (const auto& given : ep->refraction) {
              const auto r = refraction_measurement(nav, C_e, truth.C_b_s, given, *height_model, rs);
              if (!r) continue;
              const auto g = fuse(r->m.H, r->m.R, r->m.z, gate1);
              ++(g.accepted ? res.refraction.fused : res.refraction.rejected);
            }
          }
        }
      }
      if (filter.pending()) update(nav);
    }

    for (std::size_t w = 0; w < win_end.size(); ++w)
      if (k == win_end[w]) record_consistency(error_now(k), true);
    if (k % output_steps == 0 || k == n) {
      res.t.push_back(truth.samples[k].t);
      res.error.push_back(error_now(k));
      res.sigma.push_back(filter.covariance().diagonal().cwiseSqrt());
    }
  }
  res.error_final = error_now(n);
  record_consistency(res.error_final, false);
  res.nees_final = res.nees_window_end.back();
  if (twin) res.expected_consistent = twin->all_within_probability(3.0, kNavStates, 10000, splitmix64(seed ^ 0x8888));
  return res;
}

MonteCarloResult run_monte_carlo(const Trajectory& truth, const NavConfig& cfg, Case c, bool constraint, int trials,
                                 std::uint64_t seed, const SourceFactory& factory, int threads,
                                 const std::function<void(int done)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  MonteCarloResult mc;
  mc.c = c;
  mc.constraint = constraint;
  mc.trials = trials;
  mc.nees_final.assign(trials, 0.0);
  std::vector<double> pos2, vel2, att2, pos3, vel3, att3;
  int consistent = 0, twin_consistent = 0, twin_trials = 0;
  double twin_nees_sum = 0.0, expected_sum = 0.0;
  long outside_total = 0;

  // Trials run in any order on the pool; each is folded into the sums in trial order, so the result depends on
  // the seed and the trial count only, never on the thread count or which trial finished first.
  auto fold = [&](int i, TrialResult& r) {
    if (pos2.empty()) {
      mc.t = r.t;
      for (auto* v : {&pos2, &vel2, &att2, &pos3, &vel3, &att3}) v->assign(r.t.size(), 0.0);
    }
    for (std::size_t j = 0; j < r.t.size(); ++j) {
      const StateVec& e = r.error[j];
      const StateVec& s = r.sigma[j];
      pos2[j] += e.segment<3>(ix::r).squaredNorm();
      vel2[j] += e.segment<3>(ix::v).squaredNorm();
      att2[j] += e.segment<3>(ix::th).squaredNorm();
      pos3[j] += 3.0 * s.segment<3>(ix::r).norm();
      vel3[j] += 3.0 * s.segment<3>(ix::v).norm();
      att3[j] += 3.0 * s.segment<3>(ix::th).norm();
    }
    mc.nees_final[i] = r.nees_final;
    int outside = 0;
    std::uint32_t any = 0;
    for (std::uint32_t m : r.outside_3sigma_window_end) {
      outside += std::popcount(m);
      any |= m;
    }
    for (int j = 0; j < kNavStates; ++j) mc.trials_outside_by_component[j] += (any >> j) & 1u;
    if (!r.twin_outside_3sigma_window_end.empty()) {
      bool twin_any = false;
      for (std::uint32_t m : r.twin_outside_3sigma_window_end) twin_any |= m != 0;
      twin_consistent += twin_any ? 0 : 1;
      twin_nees_sum += r.twin_nees_final;
      expected_sum += r.expected_consistent;
      ++twin_trials;
    }
    consistent += outside == 0 ? 1 : 0;
    outside_total += outside;
    mc.checks_per_trial = static_cast<int>(r.outside_3sigma_window_end.size()) * kNavStates;
    for (auto [sum, one] :
         {std::pair{&mc.constraint_counts, &r.constraint}, std::pair{&mc.attitude_counts, &r.attitude},
          std::pair{&mc.refraction_counts, &r.refraction}}) {
      sum->fused += one->fused;
      sum->rejected += one->rejected;
    }
    mc.frames_failed += r.frames_failed;
    if (i == 0) mc.examples.push_back(std::move(r));
  };
  std::mutex mutex;
  std::vector<std::optional<TrialResult>> finished(static_cast<std::size_t>(trials));
  int folded = 0, done = 0;
  parallel_for(trials, threads, [&](int, int i) {
    const std::uint64_t s = trial_seed(seed, static_cast<std::uint64_t>(i));
    TrialResult r = run_trial(truth, cfg, c, constraint, s, factory(s));
    std::lock_guard lock(mutex);
    finished[static_cast<std::size_t>(i)] = std::move(r);
    while (folded < trials && finished[static_cast<std::size_t>(folded)]) {
      fold(folded, *finished[static_cast<std::size_t>(folded)]);
      finished[static_cast<std::size_t>(folded)].reset();
      ++folded;
    }
    if (progress) progress(++done);
  });

  const double N = trials;
  for (std::size_t j = 0; j < mc.t.size(); ++j) {
    mc.pos_rmse_m.push_back(std::sqrt(pos2[j] / N));
    mc.vel_rmse_mps.push_back(std::sqrt(vel2[j] / N));
    mc.att_rmse_rad.push_back(std::sqrt(att2[j] / N));
    mc.pos_sigma3_m.push_back(pos3[j] / N);
    mc.vel_sigma3_mps.push_back(vel3[j] / N);
    mc.att_sigma3_rad.push_back(att3[j] / N);
  }
  mc.consistent_fraction = consistent / N;
  if (twin_trials > 0) {
    mc.twin_consistent_fraction = static_cast<double>(twin_consistent) / twin_trials;
    mc.twin_nees_mean = twin_nees_sum / twin_trials;
    mc.expected_consistent_fraction = expected_sum / twin_trials;
  }
  mc.component_within_fraction = 1.0 - static_cast<double>(outside_total) / (N * std::max(1, mc.checks_per_trial));
  mc.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return mc;
}

}  // namespace starfix::nav
