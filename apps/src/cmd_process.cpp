#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "starfix/apps/calibration.hpp"
#include "starfix/apps/commands.hpp"
#include "starfix/apps/config.hpp"
#include "starfix/apps/image_list.hpp"
#include "starfix/apps/io_util.hpp"
#include "starfix/apps/pipeline.hpp"
#include "starfix/apps/sensor_bridge.hpp"
#include "starfix/core/frame_file.hpp"
#include "starfix/starid/crlb.hpp"

namespace starfix::apps {

namespace {

constexpr double kArcsec = std::numbers::pi / 180.0 / 3600.0;

struct ProcessCliOptions {
  std::vector<std::string> inputs, sets;
  std::string out, sensor, catalog, pattern_db, mode = "auto", stars_out, refraction_out, calibration,
                                                epoch = "2015-01-01T00:00:00";
  double track_sigma_deg = 0.5;
  int pattern_stars = 0, max_candidates = 0;
};

int run_process(const ProcessCliOptions& o) {
  const SensorConfig sensor = load_sensor_config(o.sensor, o.sets);
  const SolveMode mode = parse_solve_mode(o.mode);
  const std::vector<std::string> images = expand_image_list(o.inputs);
  starid::IdentifyOptions io = identify_options_for(sensor);
  if (o.pattern_stars > 0) io.pattern_stars = o.pattern_stars;
  if (o.max_candidates > 0) io.max_candidates = o.max_candidates;
  AttitudePipeline pipe(sensor, o.catalog, o.pattern_db, true, io);
  if (!o.calibration.empty()) {
    starid::DetectorCalibration c = read_calibration_fits(o.calibration);
    if (c.dark_dn.cols != sensor.camera.width_px || c.dark_dn.rows != sensor.camera.height_px)
      throw std::runtime_error(o.calibration + ": calibration of " + std::to_string(c.dark_dn.cols) + "x" +
                               std::to_string(c.dark_dn.rows) + " for a sensor of " +
                               std::to_string(sensor.camera.width_px) + "x" + std::to_string(sensor.camera.height_px));
    pipe.set_calibration(std::move(c));
  }
  const Epoch default_epoch = Epoch::parse_utc(o.epoch);

  std::ostringstream csv, stars;
  csv << "frame,status,mode,n_detected,n_matched,qw,qx,qy,qz,sigma_cross_arcsec,sigma_roll_arcsec,"
         "cov_xx_arcsec2,cov_xy_arcsec2,cov_xz_arcsec2,cov_yy_arcsec2,cov_yz_arcsec2,cov_zz_arcsec2,"
         "false_probability,candidates,detect_ms,solve_ms\n";
  stars << "frame,id,x,y,residual_x_px,residual_y_px\n";
  std::ostringstream refr;
  refr << "frame,id,refraction_arcsec,sigma_arcsec,h_g_km,predicted_arcsec,h_a_km,x,y,ux,uy,uz\n";
  Progress progress("process", images.size());
  std::optional<Quat> prior;
  double prior_sigma = 0.0;
  std::size_t solved = 0, failed_io = 0;
  for (std::size_t k = 0; k < images.size(); ++k) {
    const std::string name = std::filesystem::path(images[k]).filename().string();
    try {
      const starid::LoadedImage img = starid::load_image(images[k]);
      if (img.dn.cols != sensor.camera.width_px || img.dn.rows != sensor.camera.height_px) {
        std::ostringstream msg;
        msg << "image is " << img.dn.cols << "x" << img.dn.rows << ", the sensor " << sensor.camera.width_px << "x"
            << sensor.camera.height_px;
        throw std::runtime_error(msg.str());
      }
      const Epoch t = img.header ? img.header->t_mid : default_epoch;
      const Vec3 v = img.header ? img.header->v_i : Vec3::Zero();
      const Vec3 r = img.header ? img.header->r_i : Vec3::Zero();
      const FrameResult fr = pipe.process(img.dn, t, v, r, mode, prior, prior_sigma);
      const starid::Solution& s = fr.solution;
      csv << name << "," << starid::to_string(s.status) << "," << s.mode << "," << fr.n_detected << ","
          << s.matches.size() << ",";
      if (s.status == starid::SolveStatus::kOk) {
        const Eigen::Matrix3d P = s.P / (kArcsec * kArcsec);
        csv << std::setprecision(12) << s.q_i_s.w() << "," << s.q_i_s.x() << "," << s.q_i_s.y() << "," << s.q_i_s.z()
            << "," << std::setprecision(5) << std::sqrt(0.5 * (P(0, 0) + P(1, 1))) << "," << std::sqrt(P(2, 2)) << ","
            << P(0, 0) << "," << P(0, 1) << "," << P(0, 2) << "," << P(1, 1) << "," << P(1, 2) << "," << P(2, 2) << ","
            << s.false_probability;
        ++solved;
        prior = s.q_i_s;
        prior_sigma = o.track_sigma_deg * std::numbers::pi / 180.0;
        for (const auto& m : fr.refraction) {
          refr << name << "," << m.id << "," << std::setprecision(6) << m.refraction_rad / kArcsec << ","
               << m.sigma_rad / kArcsec << "," << m.tangent_height_m / 1000.0 << "," << m.predicted_rad / kArcsec << ","
               << m.apparent_height_m / 1000.0 << "," << m.x_px << "," << m.y_px << "," << std::setprecision(12)
               << m.u_obs_i.x() << "," << m.u_obs_i.y() << "," << m.u_obs_i.z() << "\n";
        }
        for (std::size_t m = 0; m < s.matches.size(); ++m) {
          stars << name << "," << s.matches[m].id << "," << std::setprecision(4) << s.matches[m].p.x << ","
                << s.matches[m].p.y << "," << s.residuals_px[m].x() << "," << s.residuals_px[m].y() << "\n";
        }
      } else {
        csv << ",,,,,,,,,,,,";
        if (mode == SolveMode::kAuto) prior.reset();
      }
      csv << "," << s.candidates_tried << std::setprecision(4) << "," << fr.detect_ms << "," << fr.solve_ms << "\n";
    } catch (const std::exception& e) {
      std::cerr << "\nprocess: " << e.what() << "\n";
      csv << name << ",error,,,,,,,,,,,,,,,,,,,\n";
      ++failed_io;
    }
    progress.step(k + 1);
  }
  write_text_atomic(o.out, csv.str());
  if (!o.stars_out.empty()) write_text_atomic(o.stars_out, stars.str());
  if (!o.refraction_out.empty()) write_text_atomic(o.refraction_out, refr.str());
  progress.finish(std::to_string(solved) + " of " + std::to_string(images.size()) + " frames solved, " +
                  std::to_string(failed_io) + " unreadable -> " + o.out);
  return 0;
}

// --- score ---------------------------------------------------------------------------------------------------

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  for (std::string v; std::getline(ss, v, ',');) f.push_back(v);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

struct ScoreCliOptions {
  std::string results, frames, out, refraction;
  double false_threshold_arcsec = 60.0;
};

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Refraction measurements against the TRUTH tables of the correctly solved frames.
void score_refraction(const ScoreCliOptions& o, const std::set<std::string>& solved) {
  std::ifstream in(o.refraction);
  if (!in) throw std::runtime_error(o.refraction + ": cannot open refraction measurements");
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::map<std::int64_t, std::pair<double, double>>> measured;  // frame -> id -> (R, sigma)
  while (std::getline(in, line)) {
    const auto f = split(line);
    if (f.size() < 5) continue;
    measured[f[0]][std::stoll(f[1])] = {std::stod(f[2]), std::stod(f[3])};
  }
  int n = 0, unrefracted = 0, eligible = 0, recalled = 0, bright = 0, eligible_dark = 0, recalled_dark = 0;
  int eligible_resolved = 0, recalled_resolved = 0;
  double sum_z = 0, sum_z2 = 0, max_sigma_bright = 0;
  std::vector<double> sigma_bright, crlb_bright, sigma_bright_high;  // V <= 5: reported sigma, its CRLB; h_g >= 40 km
  // SNR with the default sensor's read noise and the star's local background, measured in the frame (dark current
  // plus the limb glow, which near the limb doubles the dark-sky background): the median of an annulus 6-10 px out.
  const SensorConfig sensor = load_sensor_config("");
  starid::CrlbInput noise;
  noise.read_noise_e = sensor.detector.read_noise_e;
  noise.psf_sigma_px = sensor.optics.psf_sigma_px;
  const double ifov_arcsec = 1.0 / CameraModel(sensor.camera).focal_px() * 180.0 / std::numbers::pi * 3600.0;
  auto local_background_e = [&](const FrameFile& f, double x0, double y0) {
    std::vector<std::uint16_t> ring;
    for (int dy = -10; dy <= 10; ++dy)
      for (int dx = -10; dx <= 10; ++dx) {
        const int r2 = dx * dx + dy * dy, x = static_cast<int>(std::lround(x0)) + dx,
                  y = static_cast<int>(std::lround(y0)) + dy;
        if (r2 < 36 || r2 > 100 || x < 0 || y < 0 || x >= f.width || y >= f.height) continue;
        ring.push_back(f.dn[static_cast<std::size_t>(y) * f.width + x]);
      }
    if (ring.empty()) return sensor.detector.dark_current_e_s * sensor.detector.exposure_s;
    std::nth_element(ring.begin(), ring.begin() + static_cast<long>(ring.size() / 2), ring.end());
    return std::max(0.0, (ring[ring.size() / 2] - sensor.detector.adc_offset_dn) / sensor.detector.adc_gain_dn_per_e);
  };
  for (const std::string& frame : solved) {
    const FrameFile truth = read_frame_fits((std::filesystem::path(o.frames) / frame).string(), true, true);
    const auto it = measured.find(frame);
    for (const TruthStar& t : truth.truth) {
      noise.flux_e = t.flux_e;
      if (t.refracted && t.h_g_km >= 20.0 && t.h_g_km <= 50.0 && !(t.flags & kTruthPartlyOutside)) {
        const bool found = it != measured.end() && it->second.count(t.id);
        noise.background_e = sensor.detector.dark_current_e_s * sensor.detector.exposure_s;
        if (starid::star_snr(noise) >= 10.0) ++eligible_dark, recalled_dark += found;
        noise.background_e = local_background_e(truth, t.x_px, t.y_px);
        if (starid::star_snr(noise) >= 10.0) {
          ++eligible, recalled += found;
          // One image of two stars (another drawn within 2 px, at least a tenth as bright) cannot be measured as
          // either: counted apart.
          bool unresolved = false;
          for (const TruthStar& u : truth.truth)
            unresolved = unresolved ||
                         (&u != &t && std::hypot(u.x_px - t.x_px, u.y_px - t.y_px) < 2.0 && u.flux_e >= 0.1 * t.flux_e);
          if (!unresolved) ++eligible_resolved, recalled_resolved += found;
        }
      }
      if (it == measured.end() || !it->second.count(t.id)) continue;
      const auto [R, sigma] = it->second.at(t.id);
      if (!t.refracted) {
        ++unrefracted;
        continue;
      }
      const double z = (R - t.refraction_arcsec) / sigma;
      sum_z += z;
      sum_z2 += z * z;
      ++n;
      if (t.vmag <= 5.0) {
        max_sigma_bright = std::max(max_sigma_bright, sigma), ++bright;
        // The physical limit of this star in this frame: its dimmed flux on its measured background.
        noise.background_e = local_background_e(truth, t.x_px, t.y_px);
        sigma_bright.push_back(sigma);
        crlb_bright.push_back(starid::crlb_x_phase_averaged(noise, 4) * ifov_arcsec);
        if (t.h_g_km >= 40.0) sigma_bright_high.push_back(sigma);
      }
    }
  }
  const auto within_1arcsec = std::count_if(sigma_bright.begin(), sigma_bright.end(), [](double s) { return s <= 1.0; });
  std::cout << std::fixed << std::setprecision(3) << "refraction stars measured:    " << n << "\n"
            << "  normalised error mean / RMS: " << sum_z / std::max(1, n) << " / "
            << std::sqrt(sum_z2 / std::max(1, n)) << "\n"
            << "  recall (20-50 km, SNR >= 10): " << recalled << " of " << eligible << " ("
            << 100.0 * recalled / std::max(1, eligible) << " %; SNR from the dark sky alone: " << recalled_dark
            << " of " << eligible_dark << ", " << 100.0 * recalled_dark / std::max(1, eligible_dark) << " %)\n"
            << "  recall without unresolved pairs (another star within 2 px): " << recalled_resolved << " of "
            << eligible_resolved << " (" << 100.0 * recalled_resolved / std::max(1, eligible_resolved) << " %)\n"
            << "  unrefracted stars flagged:   " << unrefracted << "\n"
            << "  largest sigma for V <= 5:    " << max_sigma_bright << " arcsec (" << bright << " stars)\n"
            << "  V <= 5: median sigma " << median(sigma_bright) << " arcsec, median Cramer-Rao bound of the centroid "
            << median(crlb_bright) << " arcsec (dimmed flux on the local background; sigma also holds the attitude)"
            << "; h_g >= 40 km: median sigma " << median(sigma_bright_high) << " arcsec (" << sigma_bright_high.size()
            << " stars)\n"
            << "  V <= 5: sigma <= 1 arcsec for " << within_1arcsec << " of " << sigma_bright.size() << " ("
            << 100.0 * static_cast<double>(within_1arcsec) / static_cast<double>(std::max<std::size_t>(1, sigma_bright.size()))
            << " %)\n";
}

int run_score(const ScoreCliOptions& o) {
  std::ifstream in(o.results);
  if (!in) throw std::runtime_error(o.results + ": cannot open results");
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::size_t> col;
  const auto header = split(line);
  for (std::size_t k = 0; k < header.size(); ++k) col[header[k]] = k;
  for (const char* c : {"frame", "status", "qw", "qx", "qy", "qz", "cov_xx_arcsec2", "cov_zz_arcsec2", "solve_ms"}) {
    if (!col.count(c)) throw std::runtime_error(o.results + ":1: missing column '" + std::string(c) + "'");
  }
  int frames = 0, correct = 0, wrong = 0, unsolved = 0;
  std::set<std::string> solved_frames;
  double sum_cross2 = 0, sum_roll2 = 0, sum_pred_cross2 = 0, sum_nees = 0;
  std::vector<double> solve_ms;
  std::ostringstream per_frame;
  per_frame << "frame,status,error_cross_arcsec,error_roll_arcsec,nees\n";
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const auto f = split(line);
    if (f.size() < header.size())
      throw std::runtime_error(o.results + ":" + std::to_string(line_no) + ": too few columns");
    ++frames;
    if (f[col["status"]] != "ok") {
      ++unsolved;
      per_frame << f[col["frame"]] << ",unsolved,,,\n";
      continue;
    }
    const std::string path = (std::filesystem::path(o.frames) / f[col["frame"]]).string();
    const FrameFile truth = read_frame_fits(path, false, false);
    if (!truth.header) throw std::runtime_error(path + ": no truth attitude in the header");
    const Quat q(std::stod(f[col["qw"]]), std::stod(f[col["qx"]]), std::stod(f[col["qy"]]), std::stod(f[col["qz"]]));
    const Mat3 C_est = q.normalized().toRotationMatrix().transpose();
    const Mat3 C_true = truth.header->q_i_s.normalized().toRotationMatrix().transpose();
    // C_true = exp(-[theta x]) C_est, theta in the sensor frame (the convention of the reported covariance).
    const Vec3 theta = -rotvec_from_dcm(C_true * C_est.transpose()) / kArcsec;
    const double cross = std::hypot(theta.x(), theta.y()), roll = std::abs(theta.z());
    solve_ms.push_back(std::stod(f[col["solve_ms"]]));
    if (theta.norm() > o.false_threshold_arcsec) {
      ++wrong;
      per_frame << f[col["frame"]] << ",false," << cross << "," << roll << ",\n";
      continue;
    }
    ++correct;
    solved_frames.insert(f[col["frame"]]);
    Eigen::Matrix3d P;
    P << std::stod(f[col["cov_xx_arcsec2"]]), std::stod(f[col["cov_xy_arcsec2"]]), std::stod(f[col["cov_xz_arcsec2"]]),
        std::stod(f[col["cov_xy_arcsec2"]]), std::stod(f[col["cov_yy_arcsec2"]]), std::stod(f[col["cov_yz_arcsec2"]]),
        std::stod(f[col["cov_xz_arcsec2"]]), std::stod(f[col["cov_yz_arcsec2"]]), std::stod(f[col["cov_zz_arcsec2"]]);
    const double nees = theta.dot(P.inverse() * theta);
    sum_cross2 += 0.5 * (theta.x() * theta.x() + theta.y() * theta.y());
    sum_roll2 += theta.z() * theta.z();
    sum_pred_cross2 += 0.5 * (P(0, 0) + P(1, 1));
    sum_nees += nees;
    per_frame << f[col["frame"]] << ",correct," << cross << "," << roll << "," << nees << "\n";
  }
  if (!o.out.empty()) write_text_atomic(o.out, per_frame.str());
  std::sort(solve_ms.begin(), solve_ms.end());
  auto pct = [&](double p) {
    return solve_ms.empty() ? 0.0 : solve_ms[static_cast<std::size_t>(p * static_cast<double>(solve_ms.size() - 1))];
  };
  const double n = static_cast<double>(std::max(1, correct));
  if (!o.refraction.empty()) score_refraction(o, solved_frames);
  std::cout << std::fixed << std::setprecision(3);
  std::cout << "frames:                 " << frames << "\n"
            << "correct:                " << correct << " (" << 100.0 * correct / std::max(1, frames) << " %)\n"
            << "false (> " << o.false_threshold_arcsec << "\"):          " << wrong << "\n"
            << "unsolved:               " << unsolved << "\n"
            << "cross-boresight RMS:    " << std::sqrt(sum_cross2 / n) << " arcsec per axis (predicted "
            << std::sqrt(sum_pred_cross2 / n) << ", ratio " << std::sqrt(sum_cross2 / sum_pred_cross2) << ")\n"
            << "roll RMS:               " << std::sqrt(sum_roll2 / n) << " arcsec\n"
            << "NEES mean (3 dof):      " << sum_nees / n << "\n"
            << "solve time median/p99:  " << pct(0.5) << " / " << pct(0.99) << " ms\n";
  return wrong ? 1 : 0;
}

}  // namespace

void add_process_commands(CLI::App& parent, CommandList& out) {
  CLI::App* cmd =
      parent.add_subcommand("process", "Images to attitudes: detection, identification, attitude with covariance");
  auto o = std::make_shared<ProcessCliOptions>();
  cmd->add_option("images", o->inputs, "Image files or folders (FITS frames carry epoch and velocity)")->required();
  cmd->add_option("--out", o->out, "Output CSV, one row per frame")->required();
  cmd->add_option("--sensor", o->sensor, "Sensor YAML");
  cmd->add_option("--set", o->sets, "Override a sensor key");
  cmd->add_option("--catalog", o->catalog, "Catalogue FITS (default: the built one)");
  cmd->add_option("--pattern-db", o->pattern_db, "Pattern database file (built when missing or stale)");
  cmd->add_option("--mode", o->mode,
                  "lis: lost-in-space every frame; track: from the previous solution; auto: track, "
                  "lost-in-space when tracking fails")
      ->check(CLI::IsMember({"lis", "track", "auto"}))
      ->capture_default_str();
  cmd->add_option("--track-sigma-deg", o->track_sigma_deg, "Prior attitude uncertainty between frames")
      ->capture_default_str();
  cmd->add_option("--pattern-stars", o->pattern_stars, "Brightest detections that form lost-in-space patterns");
  cmd->add_option("--max-candidates", o->max_candidates, "Patterns verified before a frame is given up");
  cmd->add_option("--calibration", o->calibration,
                  "Dark and flat-field calibration FITS (starfix calibrate): applied to every frame first");
  cmd->add_option("--stars-out", o->stars_out, "Per-star CSV: frame,id,x,y,residual_x_px,residual_y_px");
  cmd->add_option(
      "--refraction-out", o->refraction_out,
      "Refraction stars: frame,id,refraction_arcsec,sigma_arcsec,h_g_km,predicted_arcsec,h_a_km,x,y,ux,uy,uz");
  cmd->add_option("--epoch", o->epoch, "UTC epoch for images without a starfix header")->capture_default_str();
  out.push_back({cmd, [o] { return run_process(*o); }});

  CLI::App* score = parent.add_subcommand("score", "Score process results against the frames' truth");
  auto so = std::make_shared<ScoreCliOptions>();
  score->add_option("--results", so->results, "CSV written by starfix process")->required();
  score->add_option("--frames", so->frames, "Folder of the FITS frames (truth in their headers)")->required();
  score->add_option("--out", so->out, "Per-frame CSV: frame,status,error_cross_arcsec,error_roll_arcsec,nees");
  score->add_option("--refraction", so->refraction, "Refraction CSV from process --refraction-out, scored too");
  score
      ->add_option("--false-threshold", so->false_threshold_arcsec,
                   "Attitude error that makes a solution false, arcsec")
      ->capture_default_str();
  out.push_back({score, [so] { return run_score(*so); }});
}

}  // namespace starfix::apps
