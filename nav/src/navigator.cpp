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

#include "starfix/core/bytes.hpp"
#include "starfix/core/linalg.hpp"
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

namespace {

// The update cadences of a trial in IMU steps.
struct Cadence {
  std::size_t filter = 0, output = 0, star = 0, constraint = 0;
};
Cadence cadence_of(const NavConfig& cfg, double dt) {
  const FilterConfig& fc = cfg.filter;
  Cadence c;
  c.filter = steps_of(fc.step_s, dt, "filter.step_s");
  c.output = steps_of(fc.output_interval_s, dt, "filter.output_interval_s");
  c.star = steps_of(1.0 / cfg.star_rate_hz, dt, "1 / star_rate_hz");
  c.constraint = steps_of(fc.constraint_interval_s, dt, "filter.constraint_interval_s");
  if (c.star % c.filter || c.constraint % c.filter)
    throw std::invalid_argument("nav: star and constraint intervals must be multiples of filter.step_s");
  return c;
}

// The filter's prior: 1 sigma of every state (the initial errors, the IMU biases, the refraction model's bias).
StateVec prior_sigma(const NavConfig& cfg) {
  const InitialErrors& ie = cfg.initial;
  StateVec sigma0;
  sigma0 << Vec3::Constant(ie.position_m), Vec3::Constant(ie.velocity_mps),
      Vec3::Constant(ie.attitude_arcsec * kArcsec), Vec3::Constant(cfg.imu.gyro_bias()),
      Vec3::Constant(cfg.imu.accel_bias()), cfg.filter.refraction_bias_sigma_m;
  return sigma0;
}

// Initial errors drawn from the filter's own P0 (so NEES tests the filter, not a mismatch of P0).
NavSolution initial_solution(const TruthSample& s0, const InitialErrors& ie, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  auto draw = [&](double sigma) { return Vec3(sigma * normal(rng), sigma * normal(rng), sigma * normal(rng)); };
  NavSolution nav0;
  nav0.r_i = s0.r_i + draw(ie.position_m);
  nav0.v_i = s0.v_i + draw(ie.velocity_mps);
  nav0.C_i_b = dcm_from_rotvec(-draw(ie.attitude_arcsec * kArcsec)) * s0.q_i_b.toRotationMatrix();
  return nav0;
}

// One trial: the SINS on the simulated IMU, the information filter (and its linear twin) fed by the sources at
// their cadences, and the consistency records.
class Trial {
 public:
  Trial(const Trajectory& truth, const NavConfig& cfg, Case c, bool constraint, std::uint64_t seed,
        const StarSensorSource& source)
      : truth_(truth),
        cfg_(cfg),
        fc_(cfg.filter),
        case_(c),
        constraint_(constraint),
        source_(source),
        steps_(cadence_of(cfg, truth.dt)),
        imu_(cfg.imu, truth.dt, splitmix64(seed ^ 0x1111)),
        sigma0_(prior_sigma(cfg)),
        filter_(P0(), sigma0_),
        sins_(truth.gravity, initial_solution(truth.samples.front(), cfg.initial, splitmix64(seed ^ 0x2222)),
              truth.dt) {
    if (cfg.linear_twin) twin_.emplace(P0(), sigma0_, splitmix64(seed ^ 0x7777));
    q_ << Vec3::Constant(std::pow(cfg.imu.arw(), 2)), Vec3::Constant(std::pow(cfg.imu.vrw(), 2));
    gate1_ = fc_.gate_probability > 0.0 ? chi2_quantile(fc_.gate_probability, 1) : 0.0;
    gate3_ = fc_.gate_probability > 0.0 ? chi2_quantile(fc_.gate_probability, 3) : 0.0;
    if (fc_.raytraced_refraction_model)
      height_model_ = std::make_unique<RayTracedHeightModel>(RefractionTable::us76());
    else
      height_model_ = std::make_unique<FittedHeightModel>();
    constraint_noise_ = {cfg.imu.vrw(), fc_.constraint_interval_s, fc_.constraint_extra_sigma_ug};
    refraction_.min_height_m = fc_.refraction_min_km * 1e3;
    refraction_.max_height_m = fc_.refraction_max_km * 1e3;
    refraction_.model_sigma_m = fc_.refraction_model_sigma_m;
    refraction_.bias_state = fc_.refraction_bias_state;
    // Window bookkeeping: star epochs and the window ends (where consistency is checked).
    for (const auto& w : truth.spec.windows) {
      win_start_.push_back(truth.index(w.start_s));
      win_end_.push_back(truth.index(w.end_s));
    }
  }

  TrialResult run(std::uint64_t seed) {
    const std::size_t n = truth_.samples.size() - 1;
    for (std::size_t k = 1; k <= n; ++k) {
      const ImuIncrement raw = imu_.measure(truth_.increments[k]);
      const bool free_flight = !truth_.increments[k].powered;
      const bool integrate = !(constraint_ && free_flight);
      sins_.step(raw, integrate);
      f_sum_ += sins_.f_i();
      if (constraint_ && free_flight) {
        constraint_dv_ += raw.dv_b;
        ++constraint_n_;
      } else {
        constraint_dv_.setZero();
        constraint_n_ = 0;
      }
      if (k % steps_.filter == 0) filter_step(k, integrate);
      for (std::size_t w = 0; w < win_end_.size(); ++w)
        if (k == win_end_[w]) record_consistency(error_now(k), true);
      if (k % steps_.output == 0 || k == n) {
        res_.t.push_back(truth_.samples[k].t);
        res_.error.push_back(error_now(k));
        res_.sigma.push_back(filter_.covariance().diagonal().cwiseSqrt());
      }
    }
    res_.error_final = error_now(n);
    record_consistency(res_.error_final, false);
    res_.nees_final = res_.nees_window_end.back();
    if (twin_)
      res_.expected_consistent = twin_->all_within_probability(3.0, kNavStates, 10000, splitmix64(seed ^ 0x8888));
    return std::move(res_);
  }

 private:
  StateMat P0() const { return sigma0_.array().square().matrix().asDiagonal(); }

  // Every fused measurement goes to the twin too, with the same H and R.
  InformationFilter::GateResult fuse(const Measurement& m, double gate, SourceCounts& counts) {
    const auto g = filter_.add(m.H, m.R, m.z, gate);
    if (g.accepted && twin_) twin_->add(m.H, m.R);
    ++(g.accepted ? counts.fused : counts.rejected);
    return g;
  }
  void update(NavSolution& nav) {
    apply_feedback(nav, filter_.update_and_reset());
    if (twin_) twin_->update();
  }

  // Prediction over the filter step, then the measurements due at it.
  void filter_step(std::size_t k, bool integrate) {
    NavSolution& nav = sins_.solution();
    const Vec3 f_i = f_sum_ / static_cast<double>(steps_.filter);
    f_sum_.setZero();
    const Discrete d =
        discretize(error_dynamics(nav, f_i, integrate, truth_.gravity), noise_input(nav, integrate), q_, fc_.step_s);
    filter_.predict(d.Phi, d.Qd);
    if (twin_) twin_->predict(d);

    // The virtual observation: in free flight the accelerometer must read zero, so its mean output is its bias.
    if (constraint_n_ == steps_.constraint) {
      fuse(constraint_measurement(nav, constraint_dv_, constraint_n_, truth_.dt, constraint_noise_), gate3_,
           res_.constraint);
      constraint_dv_.setZero();
      constraint_n_ = 0;
    }
    const auto& windows = truth_.spec.windows;
    while (window_ < windows.size() && k > win_end_[window_]) ++window_;
    const bool in_window = window_ < windows.size() && k >= win_start_[window_] && k <= win_end_[window_];
    if (case_ != Case::sins && in_window && (k - win_start_[window_]) % steps_.star == 0) {
      const std::optional<StarEpoch> ep = source_(truth_.samples[k], nav, window_);
      if (ep)
        fuse_star_epoch(k, *ep, nav);
      else
        ++res_.frames_failed;
    }
    if (filter_.pending()) update(nav);
  }

  void fuse_star_epoch(std::size_t k, const StarEpoch& ep, NavSolution& nav) {
    if (ep.attitude_valid) fuse(attitude_measurement(nav, ep.q_i_s, ep.cov_s, truth_.C_b_s), gate3_, res_.attitude);
    if (case_ != Case::rcns) return;
    // The refraction stars are formed with the SINS attitude (lever arm L ~ 3000 km): fuse what is pending (this
    // frame's attitude) first, so they are linearised about an attitude known to ~0.3" rather than the ~10" of a
    // window's start (R itself is 5-300"). Sequential updates of independent measurements equal the joint one.
    if (filter_.pending()) update(nav);
    const Mat3 C_e = truth_.C_e_i(truth_.samples[k].t);
    RefractionSettings rs = refraction_;
    const std::size_t w0 = win_start_[window_], w1 = win_end_[window_];
    rs.frames_in_window = [&](double h_m, double h_rate_mps) {
      return frames_in_band(h_m, h_rate_mps, truth_.samples[k].t, truth_.samples[w0].t, cfg_.star_rate_hz,
                            static_cast<int>((w1 - w0) / steps_.star) + 1, fc_.refraction_min_km * 1e3,
                            fc_.refraction_max_km * 1e3);
    };
    for (const auto& given : ep.refraction)
      if (const auto r = refraction_measurement(nav, C_e, truth_.C_b_s, given, *height_model_, rs))
        fuse(r->m, gate1_, res_.refraction);
  }

  StateVec error_now(std::size_t k) const {
    const TruthSample& s = truth_.samples[k];
    return navigation_error(sins_.solution(), s.r_i, s.v_i, s.q_i_b.toRotationMatrix(), imu_.errors().b_g,
                            imu_.errors().b_a);
  }

  // NEES at each window end and at the end; the 3-sigma checks (the consistency test) at the window ends.
  void record_consistency(const StateVec& e, bool window_end) {
    // The marginal covariance of the states with a truth (the refraction bias has none).
    const StateMat P = filter_.covariance();
    const Eigen::Matrix<double, kNavStates, 1> en = e.head<kNavStates>(), s = sigma0_.head<kNavStates>();
    const Eigen::Matrix<double, kNavStates, kNavStates> Pn =
        s.cwiseInverse().asDiagonal() * P.topLeftCorner<kNavStates, kNavStates>() * s.cwiseInverse().asDiagonal();
    const Eigen::Matrix<double, kNavStates, 1> es = en.cwiseQuotient(s);
    res_.nees_window_end.push_back(es.dot(solve_symmetric(Pn, es).col(0)));
    const auto sd = P.diagonal().head<kNavStates>().cwiseSqrt();
    auto outside_3sigma = [&sd](const StateVec& err) {
      std::uint32_t mask = 0;
      for (int j = 0; j < kNavStates; ++j)
        if (std::abs(err(j)) > 3.0 * sd(j)) mask |= 1u << j;
      return mask;
    };
    if (window_end) res_.outside_3sigma_window_end.push_back(outside_3sigma(e));
    if (twin_) {
      const StateVec et = twin_->error();
      if (window_end) {
        res_.twin_outside_3sigma_window_end.push_back(outside_3sigma(et));
        twin_->mark_check();
      }
      const Eigen::Matrix<double, kNavStates, 1> ets = et.head<kNavStates>().cwiseQuotient(s);
      res_.twin_nees_final = ets.dot(solve_symmetric(Pn, ets).col(0));
    }
  }

  const Trajectory& truth_;
  const NavConfig& cfg_;
  const FilterConfig& fc_;
  Case case_;
  bool constraint_;
  const StarSensorSource& source_;
  Cadence steps_;
  ImuSimulator imu_;
  StateVec sigma0_;
  InformationFilter filter_;
  std::optional<LinearTwin> twin_;
  Sins sins_;
  Eigen::Matrix<double, 6, 1> q_;
  double gate1_ = 0.0, gate3_ = 0.0;
  std::unique_ptr<HeightModel> height_model_;
  ConstraintNoise constraint_noise_;
  RefractionSettings refraction_;
  std::vector<std::size_t> win_start_, win_end_;
  std::size_t window_ = 0;
  Vec3 f_sum_ = Vec3::Zero(), constraint_dv_ = Vec3::Zero();
  std::size_t constraint_n_ = 0;
  TrialResult res_;
};

}  // namespace

TrialResult run_trial(const Trajectory& truth, const NavConfig& cfg, Case c, bool constraint, std::uint64_t seed,
                      const StarSensorSource& source) {
  return Trial(truth, cfg, c, constraint, seed, source).run(seed);
}

namespace {
// State vectors travel as their doubles (an Eigen vector is not trivially copyable as a type).
void put_states(ByteWriter& w, const std::vector<StateVec>& v) {
  std::vector<double> flat;
  flat.reserve(v.size() * kStates);
  for (const StateVec& x : v) flat.insert(flat.end(), x.data(), x.data() + kStates);
  w.put_vector(flat);
}
std::vector<StateVec> get_states(ByteReader& in) {
  const std::vector<double> flat = in.get_vector<double>();
  if (flat.size() % kStates) throw std::runtime_error("trial result: state vectors cut short");
  std::vector<StateVec> v(flat.size() / kStates);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = Eigen::Map<const StateVec>(flat.data() + k * kStates);
  return v;
}
}  // namespace

std::string encode_trial(const TrialResult& r) {
  ByteWriter w;
  w.put_vector(r.t);
  put_states(w, r.error);
  put_states(w, r.sigma);
  w.put_vector(r.nees_window_end);
  w.put_vector(r.outside_3sigma_window_end);
  w.put_vector(r.twin_outside_3sigma_window_end);
  w.put(r.twin_nees_final);
  w.put(r.expected_consistent);
  for (const SourceCounts* n : {&r.constraint, &r.attitude, &r.refraction}) w.put(*n);
  w.put(r.frames_failed);
  w.put(r.nees_final);
  put_states(w, {r.error_final});
  return w.take();
}

TrialResult decode_trial(std::string_view bytes) {
  ByteReader in(bytes);
  TrialResult r;
  r.t = in.get_vector<double>();
  r.error = get_states(in);
  r.sigma = get_states(in);
  r.nees_window_end = in.get_vector<double>();
  r.outside_3sigma_window_end = in.get_vector<std::uint32_t>();
  r.twin_outside_3sigma_window_end = in.get_vector<std::uint32_t>();
  r.twin_nees_final = in.get<double>();
  r.expected_consistent = in.get<double>();
  for (SourceCounts* n : {&r.constraint, &r.attitude, &r.refraction}) *n = in.get<SourceCounts>();
  r.frames_failed = in.get<int>();
  r.nees_final = in.get<double>();
  const std::vector<StateVec> last = get_states(in);
  if (last.size() != 1) throw std::runtime_error("trial result: no final error");
  r.error_final = last.front();
  if (!in.done()) throw std::runtime_error("trial result: trailing bytes");
  return r;
}

MonteCarloResult run_monte_carlo(const Trajectory& truth, const NavConfig& cfg, Case c, bool constraint, int trials,
                                 std::uint64_t seed, const SourceFactory& factory, int threads,
                                 const std::function<void(int done)>& progress) {
  return run_monte_carlo(truth, cfg, c, constraint, trials, seed, factory, *make_thread_queue(threads), progress);
}

namespace {

// One row's sums over its trials, folded in trial order, so that the result depends on the seed and the trial count
// only, never on the layout or which trial finished first.
class MonteCarloSums {
 public:
  MonteCarloSums(Case c, bool constraint, int trials) {
    mc_.c = c;
    mc_.constraint = constraint;
    mc_.trials = trials;
    mc_.nees_final.assign(trials, 0.0);
    mc_.error_final.assign(trials, StateVec::Zero());
    mc_.sigma_final.assign(trials, StateVec::Zero());
  }

  void add(int i, TrialResult& r) {
    if (pos2_.empty()) {
      mc_.t = r.t;
      for (auto* v : {&pos2_, &vel2_, &att2_, &pos3_, &vel3_, &att3_}) v->assign(r.t.size(), 0.0);
    }
    for (std::size_t j = 0; j < r.t.size(); ++j) {
      const StateVec& e = r.error[j];
      const StateVec& s = r.sigma[j];
      pos2_[j] += e.segment<3>(ix::r).squaredNorm();
      vel2_[j] += e.segment<3>(ix::v).squaredNorm();
      att2_[j] += e.segment<3>(ix::th).squaredNorm();
      pos3_[j] += 3.0 * s.segment<3>(ix::r).norm();
      vel3_[j] += 3.0 * s.segment<3>(ix::v).norm();
      att3_[j] += 3.0 * s.segment<3>(ix::th).norm();
    }
    mc_.nees_final[i] = r.nees_final;
    if (!r.t.empty()) {
      mc_.error_final[i] = r.error.back();
      mc_.sigma_final[i] = r.sigma.back();
    }
    int outside = 0;
    std::uint32_t any = 0;
    for (std::uint32_t m : r.outside_3sigma_window_end) {
      outside += std::popcount(m);
      any |= m;
    }
    for (int j = 0; j < kNavStates; ++j) mc_.trials_outside_by_component[j] += (any >> j) & 1u;
    if (!r.twin_outside_3sigma_window_end.empty()) {
      bool twin_any = false;
      for (std::uint32_t m : r.twin_outside_3sigma_window_end) twin_any |= m != 0;
      twin_consistent_ += twin_any ? 0 : 1;
      twin_nees_sum_ += r.twin_nees_final;
      expected_sum_ += r.expected_consistent;
      ++twin_trials_;
    }
    consistent_ += outside == 0 ? 1 : 0;
    outside_total_ += outside;
    mc_.checks_per_trial = static_cast<int>(r.outside_3sigma_window_end.size()) * kNavStates;
    for (auto [sum, one] :
         {std::pair{&mc_.constraint_counts, &r.constraint}, std::pair{&mc_.attitude_counts, &r.attitude},
          std::pair{&mc_.refraction_counts, &r.refraction}}) {
      sum->fused += one->fused;
      sum->rejected += one->rejected;
    }
    mc_.frames_failed += r.frames_failed;
    if (i == 0) mc_.examples.push_back(std::move(r));
  }

  MonteCarloResult finish(double seconds) {
    const double N = mc_.trials;
    for (std::size_t j = 0; j < mc_.t.size(); ++j) {
      mc_.pos_rmse_m.push_back(std::sqrt(pos2_[j] / N));
      mc_.vel_rmse_mps.push_back(std::sqrt(vel2_[j] / N));
      mc_.att_rmse_rad.push_back(std::sqrt(att2_[j] / N));
      mc_.pos_sigma3_m.push_back(pos3_[j] / N);
      mc_.vel_sigma3_mps.push_back(vel3_[j] / N);
      mc_.att_sigma3_rad.push_back(att3_[j] / N);
    }
    mc_.consistent_fraction = consistent_ / N;
    if (twin_trials_ > 0) {
      mc_.twin_consistent_fraction = static_cast<double>(twin_consistent_) / twin_trials_;
      mc_.twin_nees_mean = twin_nees_sum_ / twin_trials_;
      mc_.expected_consistent_fraction = expected_sum_ / twin_trials_;
    }
    mc_.component_within_fraction = 1.0 - static_cast<double>(outside_total_) / (N * std::max(1, mc_.checks_per_trial));
    mc_.seconds = seconds;
    return std::move(mc_);
  }

 private:
  MonteCarloResult mc_;
  std::vector<double> pos2_, vel2_, att2_, pos3_, vel3_, att3_;
  int consistent_ = 0, twin_consistent_ = 0, twin_trials_ = 0;
  double twin_nees_sum_ = 0.0, expected_sum_ = 0.0;
  long outside_total_ = 0;
};

}  // namespace

MonteCarloResult run_monte_carlo(const Trajectory& truth, const NavConfig& cfg, Case c, bool constraint, int trials,
                                 std::uint64_t seed, const SourceFactory& factory, WorkQueue& queue,
                                 const std::function<void(int done)>& progress) {
  std::vector<MonteCarloResult> rows =
      run_monte_carlo_rows(truth, {{cfg, c, constraint, factory}}, trials, seed, queue, progress);
  return std::move(rows.front());
}

std::vector<MonteCarloResult> run_monte_carlo_rows(const Trajectory& truth, const std::vector<MonteCarloRow>& rows,
                                                   int trials, std::uint64_t seed, WorkQueue& queue,
                                                   const std::function<void(int done)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto n_rows = rows.size();
  std::vector<MonteCarloSums> sums;
  for (const MonteCarloRow& row : rows) sums.emplace_back(row.c, row.constraint, trials);
  std::vector<double> seconds(n_rows, 0.0);
  // Item k is trial k % trials of row k / trials; each row's finished trials wait for the ones before them.
  std::vector<std::optional<TrialResult>> finished(n_rows * static_cast<std::size_t>(trials));
  std::vector<int> folded(n_rows, 0);
  int done = 0;
  std::string first_error;
  queue.run(
      static_cast<int>(finished.size()),
      [&](int, int k) {
        const MonteCarloRow& row = rows[static_cast<std::size_t>(k / trials)];
        const std::uint64_t s = trial_seed(seed, static_cast<std::uint64_t>(k % trials));
        return encode_trial(run_trial(truth, row.cfg, row.c, row.constraint, s, row.factory(s)));
      },
      [&](int k, std::string bytes) {
        finished[static_cast<std::size_t>(k)] = decode_trial(bytes);
        const auto r = static_cast<std::size_t>(k / trials);
        const std::size_t first = r * static_cast<std::size_t>(trials);
        while (folded[r] < trials && finished[first + folded[r]]) {
          sums[r].add(folded[r], *finished[first + folded[r]]);
          finished[first + folded[r]].reset();
          if (++folded[r] == trials)
            seconds[r] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
        if (progress) progress(++done);
      },
      [&](int k, const std::string& message) {
        if (first_error.empty())
          first_error = (n_rows > 1 ? "row " + std::to_string(k / trials) + ", " : std::string()) + "trial " +
                        std::to_string(k % trials) + ": " + message;
      });
  if (!first_error.empty()) throw std::runtime_error(first_error);
  std::vector<MonteCarloResult> out(n_rows);
  if (!queue.is_root()) return out;
  for (std::size_t r = 0; r < n_rows; ++r) out[r] = sums[r].finish(seconds[r]);
  return out;
}

}  // namespace starfix::nav
