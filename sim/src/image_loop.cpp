#include "starfix/sim/image_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <tuple>

#include "starfix/catalog/io.hpp"
#include "starfix/config/sensor_yaml.hpp"
#include "starfix/core/linalg.hpp"
#include "starfix/core/text_file.hpp"
#include "starfix/core/units.hpp"
#include "starfix/pipeline/sensor_options.hpp"
#include "starfix/sim/calibration_frames.hpp"

namespace starfix::sim {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// noise_seed 0 keeps the frames every run had before the key existed.
std::uint64_t frame_seed(std::uint64_t trial_seed, std::uint64_t noise_seed, std::size_t k) {
  const std::uint64_t draw = noise_seed == 0 ? 0 : nav::trial_seed(noise_seed, 0x6e6f697365ULL);
  return nav::trial_seed(trial_seed ^ 0xf7a3e5ULL ^ draw, k);
}

// An 8-bit stretch of the frame with the detections (grey), identified stars (green) and refraction stars (red).
void write_annotated_png(const std::string& path, const render::DigitalImage& img, const starid::ExtractResult& ex,
                         const pipeline::FrameResult& fr) {
  cv::Mat dn(img.height, img.width, CV_16U, const_cast<std::uint16_t*>(img.dn.data()));
  std::vector<std::uint16_t> sorted(img.dn);
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 100), sorted.end());
  const double lo = sorted[sorted.size() / 100];
  cv::Mat grey;
  dn.convertTo(grey, CV_8U, 255.0 / 400.0, -lo * 255.0 / 400.0);
  cv::Mat rgb;
  cv::cvtColor(grey, rgb, cv::COLOR_GRAY2BGR);
  for (const auto& s : ex.stars) cv::circle(rgb, {int(std::lround(s.x)), int(std::lround(s.y))}, 7, {160, 160, 160}, 1);
  for (int di : fr.solution.detection_index) {
    const auto& s = ex.stars[static_cast<std::size_t>(di)];
    cv::circle(rgb, {int(std::lround(s.x)), int(std::lround(s.y))}, 10, {60, 220, 60}, 2);
  }
  for (const auto& r : fr.refraction)
    cv::rectangle(rgb, {int(r.x_px) - 12, int(r.y_px) - 12}, {int(r.x_px) + 12, int(r.y_px) + 12}, {40, 40, 255}, 2);
  std::ostringstream label;
  label << fr.solution.matches.size() << " identified, " << fr.refraction.size() << " refraction stars";
  cv::putText(rgb, label.str(), {12, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.8, {255, 255, 255}, 2);
  std::vector<unsigned char> buf;
  cv::imencode(".png", rgb, buf);
  write_text_atomic(path, std::string(buf.begin(), buf.end()));
}

// The replay's diagnostics (Scenario::replay_simulated), with draws that depend on the trial and the epoch only.
std::mt19937_64 replay_rng(int trial, std::size_t k) {
  return std::mt19937_64((static_cast<std::uint64_t>(trial) + 1) * 0x9e3779b97f4a7c15ULL ^ k);
}

// The simulator's errors in place of the images' on the refraction stars: each star's R drawn about the ray-traced
// truth with its reported centroid sigma, along the vertical, as nav::SimulatedStarSensor does.
void simulate_refraction_errors(nav::StarEpoch& ep, const nav::TruthSample& t, const nav::Trajectory& truth,
                                const RefractionTable& atmosphere, int trial, std::size_t k) {
  std::mt19937_64 rng = replay_rng(trial, k);
  std::normal_distribution<double> normal;
  const Mat3 C_i_s = t.q_i_b.toRotationMatrix() * truth.C_b_s, C_e_i = truth.C_e_i(t.t);
  std::vector<nav::RefractionObservation> kept;
  for (nav::RefractionObservation r : ep.refraction) {
    if (!r.has_sensor_direction) continue;  // (every one the pipeline measured has it)
    const RefractedStar rs = refract_star(t.r_i, r.u_star_i, C_e_i, atmosphere);
    if (!rs.grazing || !rs.visible) continue;  // a false match: no truth to draw about
    const double R = rs.bending_rad + r.sigma_centroid_rad * normal(rng);
    r.u_obs_s = C_i_s.transpose() * nav::raised_direction(t.r_i, r.u_star_i, R);
    kept.push_back(r);
  }
  ep.refraction = std::move(kept);
}

// A star's key across frames and trials: its catalogue direction in 1e-4 units (~20"; the vehicle's aberration moves
// it < 0.1").
std::array<long, 3> direction_key(const Vec3& u_star_i) {
  return {std::lround(u_star_i.x() * 1e4), std::lround(u_star_i.y() * 1e4), std::lround(u_star_i.z() * 1e4)};
}

// Each refraction star's R less its scene part (in its centroid sigmas) at this epoch, where the run measured one.
void remove_scene_part(nav::StarEpoch& ep, const SceneOffsets& scene, int window, const nav::TruthSample& t,
                       const nav::Trajectory& truth, std::size_t k) {
  const Mat3 C_i_s = t.q_i_b.toRotationMatrix() * truth.C_b_s;
  for (nav::RefractionObservation& r : ep.refraction) {
    if (!r.has_sensor_direction) continue;
    const auto it = scene.find({window, direction_key(r.u_star_i), k});
    if (it == scene.end()) continue;
    const double R = nav::refraction_angle(t.r_i, r.u_star_i, C_i_s * r.u_obs_s) - it->second * r.sigma_centroid_rad;
    r.u_obs_s = C_i_s.transpose() * nav::raised_direction(t.r_i, r.u_star_i, R);
  }
}

// The simulator's error in place of the image's on the attitude, drawn with the reported covariance cov_s.
void simulate_attitude_error(nav::StarEpoch& ep, const Mat3& cov_s, const nav::TruthSample& t,
                             const nav::Trajectory& truth, int trial, std::size_t k) {
  std::mt19937_64 rng = replay_rng(trial, k);
  std::normal_distribution<double> normal;
  const Mat3 C_i_s = t.q_i_b.toRotationMatrix() * truth.C_b_s;
  const Vec3 d = Mat3(cholesky_lower(cov_s)) * Vec3(normal(rng), normal(rng), normal(rng));
  ep.q_i_s = quat_from_dcm(C_i_s * dcm_from_rotvec(d));  // C~_i_s = C_i_s exp([d x]), as the simulator's
}
}  // namespace

std::vector<std::pair<std::size_t, int>> star_epochs(const nav::Trajectory& truth, double star_rate_hz) {
  std::vector<std::pair<std::size_t, int>> out;
  const auto step = static_cast<std::size_t>(std::llround(1.0 / (star_rate_hz * truth.dt)));
  for (std::size_t w = 0; w < truth.spec.windows.size(); ++w) {
    const std::size_t k0 = truth.index(truth.spec.windows[w].start_s), k1 = truth.index(truth.spec.windows[w].end_s);
    for (std::size_t k = k0; k <= k1; k += step) out.emplace_back(k, static_cast<int>(w));
  }
  return out;
}

namespace {
CalibrationPlan calibration_plan(const config::Scenario& scenario, std::uint64_t seed) {
  CalibrationPlan plan;
  plan.dark_frames = scenario.calibration_darks;
  plan.flat_frames = scenario.calibration_flats;
  plan.seed = seed;
  return plan;
}
}  // namespace

std::uint64_t trial_calibration_seed(const config::Scenario& scenario, std::uint64_t trial_seed) {
  return nav::trial_seed(scenario.calibration_seed ^ 0xca11b4a7e0ULL, trial_seed);
}

ImageLoopResources load_image_loop_resources(const SensorConfig& sensor, const std::string& catalog_path,
                                             const std::string& pattern_db_path, const config::Scenario& scenario,
                                             std::ostream* log) {
  ImageLoopResources r;
  r.pipeline = pipeline::load_pipeline_resources(sensor, catalog_path, pattern_db_path, log);
  // The sensor's own darks and flats before the flight (the same fixed patterns as its sky frames); per trial, each
  // trial takes its own (ImageLoop::run).
  if (scenario.calibration_darks > 0 && !scenario.calibration_per_trial)
    r.calibration = std::make_shared<const starid::DetectorCalibration>(
        take_calibration_frames(sensor, calibration_plan(scenario, scenario.calibration_seed)));
  return r;
}

ImageLoop::ImageLoop(const SensorConfig& sensor, const ImageLoopResources& resources, const nav::Trajectory& truth,
                     const config::Scenario& scenario)
    : truth_(truth), scenario_(scenario), sensor_(sensor), resources_(resources) {
  renderer_ = std::make_unique<render::FrameRenderer>(
      sensor, *resources_.pipeline.index,
      render::make_rasterizer(scenario.rasterizer, sensor.camera.width_px, sensor.camera.height_px,
                              sensor.optics.psf_sigma_px)
          .rasterizer);
  pipeline_ =
      std::make_unique<pipeline::AttitudePipeline>(sensor, resources.pipeline, pipeline::identify_options_for(sensor));
  pipeline_->set_centroid(scenario.centroid);
  if (resources.calibration) pipeline_->set_calibration(resources.calibration);
}

TrialImages ImageLoop::run(int trial, std::uint64_t trial_seed, const std::string& png_dir) {
  TrialImages out;
  if (scenario_.calibration_per_trial && scenario_.calibration_darks > 0)
    pipeline_->set_calibration(std::make_shared<const starid::DetectorCalibration>(
        take_calibration_frames(sensor_, calibration_plan(scenario_, trial_calibration_seed(scenario_, trial_seed)))));
  std::optional<Quat> prior;
  int last_window = -1;
  for (const auto& [k, w] : star_epochs(truth_, scenario_.nav.star_rate_hz)) {
    const nav::TruthSample& s = truth_.samples[k];
    FrameRecord rec;
    rec.trial = trial;
    rec.window = w;
    rec.t_s = s.t;
    if (w != last_window) prior.reset();  // a new window after a slew: lost in space first
    last_window = w;
    render::Pose pose;
    pose.t = truth_.launch.plus_seconds(s.t);
    const Mat3 C_i_s = s.q_i_b.toRotationMatrix() * truth_.C_b_s;
    pose.q_i_s = quat_from_dcm(C_i_s);
    pose.r_i = s.r_i;
    pose.v_i = s.v_i;
    pose.w_is_s = truth_.C_b_s.transpose() * s.w_ib_b;
    std::optional<nav::StarEpoch> epoch;
    try {
      auto t0 = std::chrono::steady_clock::now();
      const render::RenderedFrame frame = renderer_->render(pose, frame_seed(trial_seed, scenario_.noise_seed, k));
      rec.render_ms = ms_since(t0);
      t0 = std::chrono::steady_clock::now();
      const cv::Mat dn(frame.image.height, frame.image.width, CV_16U,
                       const_cast<std::uint16_t*>(frame.image.dn.data()));
      const pipeline::FrameResult fr =
          pipeline_->process(dn, pose.t, pose.v_i, pose.r_i, pipeline::SolveMode::kAuto, prior, 200.0 * kArcsec);
      rec.process_ms = ms_since(t0);
      rec.n_detected = fr.n_detected;
      rec.mode = fr.solution.mode;
      rec.status = starid::to_string(fr.solution.status);
      if (!png_dir.empty() && (out.frames.empty() || out.frames.back().window != w)) {
        std::ostringstream name;
        name << png_dir << "/trial" << trial << "_window" << w + 1 << "_t" << std::lround(s.t) << ".png";
        write_annotated_png(name.str(), frame.image, pipeline_->last_extraction(), fr);
      }
      if (fr.solution.status == starid::SolveStatus::kOk) {
        const starid::Solution& sol = fr.solution;
        prior = sol.q_i_s;
        rec.n_matched = static_cast<int>(sol.matches.size());
        rec.n_refraction = static_cast<int>(fr.refraction.size());
        // starid: C_s_i,true = exp(-[theta x]) C_s_i,est; nav: C~_i_s = C_i_s exp([d x]) -> d = -theta, same cov.
        const Vec3 theta = -rotvec_from_dcm(C_i_s.transpose() * sol.q_i_s.toRotationMatrix());
        rec.error_arcsec = -theta / kArcsec;
        rec.sigma_arcsec = sol.P.diagonal().cwiseSqrt() / kArcsec;
        nav::StarEpoch ep;
        ep.attitude_valid = true;
        ep.q_i_s = sol.q_i_s;
        ep.cov_s = sol.P;  // as reported (the window-common part is the replay's)
        const auto& detections = pipeline_->last_extraction().stars;
        const CameraModel& cam = pipeline_->camera();
        for (const auto& r : fr.refraction) {
          nav::RefractionObservation o{r.u_star_i, r.refraction_rad, r.sigma_rad};
          // The centroid's sigma along the image direction in which refraction moves the star.
          const auto p0 = cam.project(sol.C_s_i * r.u_star_i);
          const auto p1 = cam.project(sol.C_s_i * nav::raised_direction(pose.r_i, r.u_star_i, r.refraction_rad + 1e-4));
          if (r.detection >= 0 && p0 && p1) {
            Eigen::Vector2d e(p1->x - p0->x, p1->y - p0->y);
            e.normalize();
            const Eigen::Matrix2d& cov = detections[static_cast<std::size_t>(r.detection)].cov;
            o.has_sensor_direction = true;
            o.u_obs_s = sol.C_s_i * r.u_obs_i;
            o.sigma_centroid_rad = std::sqrt(e.dot(cov * e)) / cam.focal_px();
          }
          ep.refraction.push_back(o);
        }
        epoch = ep;
      }
    } catch (const std::exception& e) {
      rec.status = std::string("error: ") + e.what();
    }
    out.epochs[k] = epoch;
    out.frames.push_back(rec);
  }
  return out;
}

void RefractionErrorStats::add(const RefractionErrorStats& o) {
  stars += o.stars;
  star_windows += o.star_windows;
  sum_e += o.sum_e;
  sum_e2 += o.sum_e2;
  sum_z2 += o.sum_z2;
  sum_n += o.sum_n;
  sum_pairs += o.sum_pairs;
  pairs += o.pairs;
  sum_slope_z2 += o.sum_slope_z2;
  beyond_3 += o.beyond_3;
  beyond_5 += o.beyond_5;
  windows_beyond_3 += o.windows_beyond_3;
  max_window_z = std::max(max_window_z, o.max_window_z);
  for (int b = 0; b < kHeightBands; ++b) {
    band_stars[b] += o.band_stars[b];
    band_sum_e[b] += o.band_sum_e[b];
    band_sum_e2[b] += o.band_sum_e2[b];
  }
  mean_normalised = stars > 0 ? sum_e / stars : 0.0;
  cross_star = pairs > 0.0 ? sum_pairs / pairs : 0.0;
  rms_normalised = stars > 0 ? std::sqrt(sum_e2 / stars) : 0.0;
  rms_window_z = star_windows > 0 ? std::sqrt(sum_z2 / star_windows) : 0.0;
  rms_window_slope_z = star_windows > 0 ? std::sqrt(sum_slope_z2 / star_windows) : 0.0;
  mean_frames = star_windows > 0 ? sum_n / star_windows : 0.0;
  const double excess = rms_window_z * rms_window_z - 1.0;
  common_sigma = mean_frames > 1.0 && excess > 0.0 ? std::sqrt(excess / (mean_frames - 1.0)) : 0.0;
}

RefractionErrorStats refraction_error_stats(const TrialImages& images, const nav::Trajectory& truth,
                                            const RefractionTable& atmosphere) {
  RefractionErrorStats out;
  // A star is known across frames by its catalogue direction (direction_key).
  struct StarWindow {
    double sum_e = 0.0, sum_t = 0.0, sum_t2 = 0.0, sum_et = 0.0;  // t from the window's start
    double sum_h = 0.0;                                           // tangent heights
    int n = 0;
  };
  std::map<std::pair<int, std::array<long, 3>>, StarWindow> groups;  // by (window, direction)
  std::vector<RefractionErrorStats::StarFrameError> frames;
  const double dt = truth.dt;
  for (const auto& [k, ep] : images.epochs) {
    if (!ep) continue;
    const nav::TruthSample& s = truth.samples.at(k);
    int window = -1;
    for (std::size_t w = 0; w < truth.spec.windows.size(); ++w)
      if (s.t >= truth.spec.windows[w].start_s - dt && s.t <= truth.spec.windows[w].end_s + dt)
        window = static_cast<int>(w);
    const Mat3 C_i_s = s.q_i_b.toRotationMatrix() * truth.C_b_s;
    const Mat3 C_e = truth.C_e_i(s.t);
    for (const auto& r : ep->refraction) {
      if (!r.has_sensor_direction || !(r.sigma_centroid_rad > 0.0)) continue;
      const RefractedStar rs = refract_star(s.r_i, r.u_star_i, C_e, atmosphere);
      if (!rs.grazing || !rs.visible) continue;
      const double R = nav::refraction_angle(s.r_i, r.u_star_i, C_i_s * r.u_obs_s);
      const double e = (R - rs.bending_rad) / r.sigma_centroid_rad;
      ++out.stars;
      out.sum_e += e;
      out.sum_e2 += e * e;
      out.beyond_3 += std::abs(e) > 3.0 ? 1 : 0;
      out.beyond_5 += std::abs(e) > 5.0 ? 1 : 0;
      const int band = static_cast<int>(
          std::floor((rs.tangent_height_m - RefractionErrorStats::kBandLowM) / RefractionErrorStats::kBandWidthM));
      if (band >= 0 && band < RefractionErrorStats::kHeightBands) {
        ++out.band_stars[band];
        out.band_sum_e[band] += e;
        out.band_sum_e2[band] += e * e;
      }
      const std::array<long, 3> dir = direction_key(r.u_star_i);
      auto& g = groups[{window, dir}];
      frames.push_back({window, dir, k, e, rs.tangent_height_m});
      const double t = window >= 0 ? s.t - truth.spec.windows[static_cast<std::size_t>(window)].start_s : s.t;
      g.sum_e += e;
      g.sum_t += t;
      g.sum_t2 += t * t;
      g.sum_et += e * t;
      g.sum_h += rs.tangent_height_m;
      ++g.n;
    }
  }
  struct WindowSums {
    double sum = 0.0, sum2 = 0.0;  // of its stars' mean errors
    int stars = 0;
  };
  std::map<int, WindowSums> windows;
  for (const auto& [key, g] : groups) {
    if (g.n < 10) continue;
    ++out.star_windows;
    out.sum_z2 += g.sum_e * g.sum_e / g.n;
    const double z = std::abs(g.sum_e) / std::sqrt(static_cast<double>(g.n));
    const double stt = g.sum_t2 - g.sum_t * g.sum_t / g.n, set = g.sum_et - g.sum_e * g.sum_t / g.n;
    if (stt > 0.0) out.sum_slope_z2 += set * set / stt;
    out.windows_beyond_3 += z > 3.0 ? 1 : 0;
    out.max_window_z = std::max(out.max_window_z, z);
    out.sum_n += g.n;
    const double m = g.sum_e / g.n;
    out.star_window_means.push_back({key.first, key.second, m, g.n, g.sum_h / g.n});
    WindowSums& w = windows[key.first];
    w.sum += m;
    w.sum2 += m * m;
    ++w.stars;
  }
  for (const auto& [index, w] : windows) {  // over ordered pairs a != b: sum m_a m_b = (sum m)^2 - sum m^2
    out.sum_pairs += w.sum * w.sum - w.sum2;
    out.pairs += static_cast<double>(w.stars) * (w.stars - 1);
  }
  for (const auto& f : frames)  // those of the star-windows counted
    if (groups.at({f.window, f.direction}).n >= 10) out.star_frame_errors.push_back(f);
  out.add({});  // fills the derived figures
  return out;
}

namespace {

// One star-window's or star-frame's values over the trials: their mean M and sample variance V.
struct AcrossTrials {
  double sum = 0.0, sum2 = 0.0;
  int trials = 0;
  void add(double v) { sum += v, sum2 += v * v, ++trials; }
  double mean() const { return sum / trials; }
  double variance() const { return (sum2 - trials * mean() * mean()) / (trials - 1.0); }
  double scene_part_squared() const { return mean() * mean() - variance() / trials; }  // unbiased for its square
};

void add_star_window_scene(const std::vector<RefractionErrorStats>& per_trial, double min_height_m, double max_height_m,
                           SceneErrorStats& out) {
  using Key = std::pair<int, std::array<long, 3>>;
  // The CSV's list: every star-window, its mean over all its frames.
  struct Listed {
    AcrossTrials m;
    double sum_n = 0.0, sum_h = 0.0;
  };
  std::map<Key, Listed> listed;
  for (const auto& trial : per_trial)
    for (const auto& g : trial.star_window_means) {
      Listed& l = listed[{g.window, g.direction}];
      l.m.add(g.mean_e);
      l.sum_n += g.frames;
      l.sum_h += g.tangent_height_m;
    }
  for (const auto& [key, l] : listed)
    if (l.m.trials >= 2)
      out.star_window_list.push_back({key.first, key.second, l.m.trials, l.sum_n / l.m.trials, l.m.mean(),
                                      std::sqrt(std::max(0.0, l.m.variance())), l.sum_h / l.m.trials});
  // The statistics: each trial's mean over the star-window's frames in the band (what the filter fuses; a star
  // whose window mean height is in the band can have frames far below it, matched to wrong detections).
  struct Sums {
    AcrossTrials m;
    double sum_inv_n = 0.0;
  };
  std::map<Key, Sums> groups;
  for (const auto& trial : per_trial) {
    std::map<Key, std::pair<double, int>> in_band;  // sum of e, frames
    for (const auto& f : trial.star_frame_errors)
      if (f.tangent_height_m >= min_height_m && f.tangent_height_m <= max_height_m) {
        auto& [sum, n] = in_band[{f.window, f.direction}];
        sum += f.e;
        ++n;
      }
    for (const auto& [key, g] : in_band) {
      Sums& s = groups[key];
      s.m.add(g.first / g.second);
      s.sum_inv_n += 1.0 / g.second;
    }
  }
  double sum_scene2 = 0.0, sum_trial2 = 0.0, sum_t = 0.0, sum_scene = 0.0;
  std::map<int, SceneErrorStats::Window> windows;
  for (const auto& [key, s] : groups) {
    const double T = s.m.trials;
    if (T < 2) continue;
    ++out.star_windows;
    sum_scene2 += s.m.scene_part_squared();
    sum_trial2 += s.m.variance() - s.sum_inv_n / T;  // less the white noise's 1/N
    sum_scene += s.m.mean();
    sum_t += T;
    SceneErrorStats::Window& w = windows[key.first];
    w.window = key.first;
    ++w.stars;
    w.mean_scene += s.m.mean();
  }
  if (out.star_windows > 0) {
    const double G = out.star_windows;
    out.mean_trials = sum_t / G;
    out.scene_sigma = std::sqrt(std::max(0.0, sum_scene2 / G));
    out.trial_sigma = std::sqrt(std::max(0.0, sum_trial2 / G));
    out.scene_mean = sum_scene / G;
  }
  for (auto& [index, w] : windows) {
    w.mean_scene /= w.stars;
    out.windows.push_back(w);
  }
}

void add_star_frame_scene(const std::vector<RefractionErrorStats>& per_trial, double min_height_m, double max_height_m,
                          SceneErrorStats& out) {
  std::map<std::tuple<int, std::array<long, 3>, std::size_t>, std::pair<AcrossTrials, double>> frames;  // and h
  for (const auto& trial : per_trial)
    for (const auto& f : trial.star_frame_errors) {
      auto& [e, h] = frames[{f.window, f.direction, f.epoch}];
      e.add(f.e);
      h = f.tangent_height_m;  // the scene's: the same in every trial
    }
  double sum_frame2 = 0.0, sum_all2 = 0.0, sum_some2 = 0.0, sum_some = 0.0;
  const auto every = static_cast<int>(per_trial.size());
  for (const auto& [key, frame] : frames) {
    const auto& [e, h] = frame;
    if (e.trials < 2) continue;
    out.star_frame_list.push_back({std::get<0>(key), std::get<1>(key), std::get<2>(key), e.trials, e.mean(),
                                   std::sqrt(std::max(0.0, e.variance())), h});
    if (!(h >= min_height_m && h <= max_height_m)) continue;
    ++out.star_frames;
    sum_frame2 += e.scene_part_squared();
    if (e.trials == every) {
      ++out.frames_in_all;
      sum_all2 += e.scene_part_squared();
    } else {
      ++out.frames_in_some;
      sum_some2 += e.scene_part_squared();
      sum_some += e.mean();
    }
  }
  auto rms = [](double sum2, int n) { return n > 0 ? std::sqrt(std::max(0.0, sum2 / n)) : 0.0; };
  out.frame_scene_sigma = rms(sum_frame2, out.star_frames);
  out.frame_scene_sigma_all = rms(sum_all2, out.frames_in_all);
  out.frame_scene_sigma_some = rms(sum_some2, out.frames_in_some);
  out.frame_mean_some = out.frames_in_some > 0 ? sum_some / out.frames_in_some : 0.0;
}

}  // namespace

SceneErrorStats scene_error_stats(const std::vector<RefractionErrorStats>& per_trial, double min_height_m,
                                  double max_height_m) {
  SceneErrorStats out;
  add_star_window_scene(per_trial, min_height_m, max_height_m, out);
  add_star_frame_scene(per_trial, min_height_m, max_height_m, out);
  return out;
}

SceneOffsets scene_offsets(const SceneErrorStats& scene) {
  SceneOffsets out;
  for (const auto& f : scene.star_frame_list) out[{f.window, f.direction, f.epoch}] = f.mean_e;
  return out;
}

nav::StarSensorSource ImageLoop::replay(std::shared_ptr<const TrialImages> images, const nav::Trajectory& truth,
                                        const config::Scenario& sc, std::shared_ptr<const SceneOffsets> scene) {
  // The window-common attitude error: N times its variance on each of a window's N frames, so that they weigh as
  // their mean with the common error (docs/e2e.md).
  const Vec3 common = Vec3(sc.correlated_cross_arcsec, sc.correlated_cross_arcsec, sc.correlated_roll_arcsec) * kArcsec;
  // Each refraction star's common part (c of its centroid sigma, docs/e2e.md) goes to the filter with the star,
  // which weighs it by the frames of the star it will fuse in the window (as for the simulated sensor). That was the
  // all-frames weighing, sqrt(1 + N c^2) on every frame, while the images also carried an error shared by all their
  // stars (a mean of -0.1 sigma: the centroids pulled up the limb glow's slope), gone since the centroid fits a
  // background plane under them.
  std::vector<Mat3> extra;
  for (const auto& w : truth.spec.windows) {
    const double n = config::frames_per_window(w, sc.nav.star_rate_hz);
    extra.push_back(n * Mat3(common.array().square().matrix().asDiagonal()));
  }
  std::map<std::size_t, int> window_of;  // truth sample -> window
  for (const auto& f : images->frames) window_of[static_cast<std::size_t>(std::llround(f.t_s / truth.dt))] = f.window;
  const double dt = truth.dt;
  const double c = sc.correlated_refraction_fraction;
  const bool sim_refraction = sc.replay_simulated == "refraction", sim_attitude = sc.replay_simulated == "attitude";
  std::shared_ptr<const RefractionTable> atmosphere;
  if (sim_refraction) atmosphere = RefractionTable::us76();
  const nav::Trajectory* tr = &truth;
  const int trial = images->frames.empty() ? 0 : images->frames.front().trial;
  return [images, dt, c, extra = std::move(extra), window_of = std::move(window_of), sim_refraction, sim_attitude,
          atmosphere, tr, trial,
          scene](const nav::TruthSample& t, const nav::NavSolution&, std::size_t) -> std::optional<nav::StarEpoch> {
    const std::size_t k = static_cast<std::size_t>(std::llround(t.t / dt));
    const auto it = images->epochs.find(k);
    if (it == images->epochs.end() || !it->second) return std::nullopt;
    nav::StarEpoch ep = *it->second;
    for (auto& r : ep.refraction) r.common_fraction = c;
    if (const auto w = window_of.find(k); w != window_of.end()) {
      ep.cov_s += extra[static_cast<std::size_t>(w->second)];
      if (scene) remove_scene_part(ep, *scene, w->second, t, *tr, k);
    }
    if (sim_refraction) simulate_refraction_errors(ep, t, *tr, *atmosphere, trial, k);
    if (sim_attitude) simulate_attitude_error(ep, it->second->cov_s, t, *tr, trial, k);  // the covariance as reported
    return ep;
  };
}

}  // namespace starfix::sim
