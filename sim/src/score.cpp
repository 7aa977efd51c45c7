#include "starfix/sim/score.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "starfix/core/camera.hpp"
#include "starfix/core/csv.hpp"
#include "starfix/core/frame_file.hpp"
#include "starfix/core/linalg.hpp"
#include "starfix/core/rotation.hpp"
#include "starfix/core/units.hpp"
#include "starfix/starid/crlb.hpp"

namespace starfix::sim {

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

AttitudeScore score_attitudes(const std::string& results_csv, const std::string& frames_dir,
                              double false_threshold_arcsec) {
  std::ifstream in(results_csv);
  if (!in) throw std::runtime_error(results_csv + ": cannot open results");
  CsvReader csv(in, results_csv);
  const std::size_t c_frame = csv.column("frame"), c_status = csv.column("status"), c_qw = csv.column("qw"),
                    c_qx = csv.column("qx"), c_qy = csv.column("qy"), c_qz = csv.column("qz"),
                    c_xx = csv.column("cov_xx_arcsec2"), c_xy = csv.column("cov_xy_arcsec2"),
                    c_xz = csv.column("cov_xz_arcsec2"), c_yy = csv.column("cov_yy_arcsec2"),
                    c_yz = csv.column("cov_yz_arcsec2"), c_zz = csv.column("cov_zz_arcsec2"),
                    c_ms = csv.column("solve_ms");
  AttitudeScore out;
  double sum_cross2 = 0, sum_roll2 = 0, sum_pred_cross2 = 0, sum_nees = 0;
  std::vector<double> solve_ms;
  std::ostringstream per_frame;
  per_frame << "frame,status,error_cross_arcsec,error_roll_arcsec,nees\n";
  std::vector<std::string> row;
  // One row: unsolved, false or correct; throws naming the file and line (or frame) at fault.
  auto score_row = [&](const std::vector<std::string>& f) {
    if (f.size() < csv.header().size()) throw std::runtime_error(csv.where() + ": too few columns");
    if (f[c_status] != "ok") {
      ++out.unsolved;
      per_frame << f[c_frame] << ",unsolved,,,\n";
      return;
    }
    const std::string path = (std::filesystem::path(frames_dir) / f[c_frame]).string();
    const FrameFile truth = read_frame_fits(path, false, false);
    if (!truth.header) throw std::runtime_error(path + ": no truth attitude in the header");
    const Quat q(csv.number(f, c_qw), csv.number(f, c_qx), csv.number(f, c_qy), csv.number(f, c_qz));
    if (std::abs(q.norm() - 1.0) > 1e-6)
      throw std::runtime_error(csv.where() + ": quaternion qw..qz has norm " + std::to_string(q.norm()) + ", not 1");
    const Mat3 C_est = q.normalized().toRotationMatrix().transpose();
    const Mat3 C_true = truth.header->q_i_s.normalized().toRotationMatrix().transpose();
    // C_true = exp(-[theta x]) C_est, theta in the sensor frame (the convention of the reported covariance).
    const Vec3 theta = -rotvec_from_dcm(C_true * C_est.transpose()) / kArcsec;
    const double cross = std::hypot(theta.x(), theta.y()), roll = std::abs(theta.z());
    Eigen::Matrix3d P;
    P << csv.number(f, c_xx), csv.number(f, c_xy), csv.number(f, c_xz), csv.number(f, c_xy), csv.number(f, c_yy),
        csv.number(f, c_yz), csv.number(f, c_xz), csv.number(f, c_yz), csv.number(f, c_zz);
    const Eigen::Matrix3d L = cholesky_lower(P);  // P = L L^T: the check and the NEES from one factorisation
    if (!L.allFinite()) throw std::runtime_error(csv.where() + ": covariance cov_*_arcsec2 is not positive definite");
    solve_ms.push_back(csv.number(f, c_ms));
    if (theta.norm() > false_threshold_arcsec) {
      ++out.wrong;
      per_frame << f[c_frame] << ",false," << cross << "," << roll << ",\n";
      return;
    }
    ++out.correct;
    out.correct_frames.insert(f[c_frame]);
    const double nees = L.triangularView<Eigen::Lower>().solve(theta).squaredNorm();
    sum_cross2 += 0.5 * (theta.x() * theta.x() + theta.y() * theta.y());
    sum_roll2 += theta.z() * theta.z();
    sum_pred_cross2 += 0.5 * (P(0, 0) + P(1, 1));
    sum_nees += nees;
    per_frame << f[c_frame] << ",correct," << cross << "," << roll << "," << nees << "\n";
  };
  while (csv.next(row)) {
    ++out.frames;
    try {
      score_row(row);
    } catch (const std::exception& e) {
      // One bad row or frame is reported and the rest are scored.
      out.bad_rows.push_back(e.what());
      if (c_frame < row.size()) per_frame << csv_quoted(row[c_frame]) << ",error,,,\n";
    }
  }
  out.per_frame_csv = per_frame.str();
  std::sort(solve_ms.begin(), solve_ms.end());
  auto pct = [&](double p) {
    return solve_ms.empty() ? 0.0 : solve_ms[static_cast<std::size_t>(p * static_cast<double>(solve_ms.size() - 1))];
  };
  const double n = static_cast<double>(std::max(1, out.correct));
  out.cross_rms_arcsec = std::sqrt(sum_cross2 / n);
  out.predicted_cross_rms_arcsec = std::sqrt(sum_pred_cross2 / n);
  out.roll_rms_arcsec = std::sqrt(sum_roll2 / n);
  out.nees_mean = sum_nees / n;
  out.solve_ms_median = pct(0.5);
  out.solve_ms_p99 = pct(0.99);
  return out;
}

RefractionScore score_refraction(const std::string& refraction_csv, const std::string& frames_dir,
                                 const std::set<std::string>& solved, const SensorConfig& sensor) {
  std::ifstream in(refraction_csv);
  if (!in) throw std::runtime_error(refraction_csv + ": cannot open refraction measurements");
  CsvReader csv(in, refraction_csv);
  const std::size_t c_frame = csv.column("frame"), c_id = csv.column("id"), c_r = csv.column("refraction_arcsec"),
                    c_sigma = csv.column("sigma_arcsec");
  std::map<std::string, std::map<std::int64_t, std::pair<double, double>>> measured;  // frame -> id -> (R, sigma)
  std::vector<std::string> row;
  while (csv.next(row)) {
    if (row.size() < 5) continue;
    measured[row[c_frame]][csv.integer(row, c_id)] = {csv.number(row, c_r), csv.number(row, c_sigma)};
  }
  RefractionScore out;
  double sum_z = 0, sum_z2 = 0;
  // SNR with the sensor's read noise and the star's local background, measured in the frame (dark current plus the
  // limb glow, which near the limb doubles the dark-sky background): the median of an annulus 6-10 px out.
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
    const FrameFile truth = read_frame_fits((std::filesystem::path(frames_dir) / frame).string(), true, true);
    const auto it = measured.find(frame);
    for (const TruthStar& t : truth.truth) {
      noise.flux_e = t.flux_e;
      if (t.refracted && t.h_g_km >= 20.0 && t.h_g_km <= 50.0 && !(t.flags & kTruthPartlyOutside)) {
        const bool found = it != measured.end() && it->second.count(t.id);
        noise.background_e = sensor.detector.dark_current_e_s * sensor.detector.exposure_s;
        if (starid::star_snr(noise) >= 10.0) ++out.eligible_dark, out.recalled_dark += found;
        noise.background_e = local_background_e(truth, t.x_px, t.y_px);
        if (starid::star_snr(noise) >= 10.0) {
          ++out.eligible, out.recalled += found;
          // One image of two stars (another drawn within 2 px, at least a tenth as bright) cannot be measured as
          // either: counted apart.
          bool unresolved = false;
          for (const TruthStar& u : truth.truth)
            unresolved = unresolved ||
                         (&u != &t && std::hypot(u.x_px - t.x_px, u.y_px - t.y_px) < 2.0 && u.flux_e >= 0.1 * t.flux_e);
          if (!unresolved) ++out.eligible_resolved, out.recalled_resolved += found;
        }
      }
      if (it == measured.end() || !it->second.count(t.id)) continue;
      const auto [R, sigma] = it->second.at(t.id);
      if (!t.refracted) {
        ++out.unrefracted;
        continue;
      }
      const double z = (R - t.refraction_arcsec) / sigma;
      sum_z += z;
      sum_z2 += z * z;
      ++out.measured;
      if (t.vmag <= 5.0) {
        out.max_sigma_bright_arcsec = std::max(out.max_sigma_bright_arcsec, sigma), ++out.bright;
        // The physical limit of this star in this frame: its dimmed flux on its measured background.
        noise.background_e = local_background_e(truth, t.x_px, t.y_px);
        out.sigma_bright_arcsec.push_back(sigma);
        out.crlb_bright_arcsec.push_back(starid::crlb_x_phase_averaged(noise, 4) * ifov_arcsec);
        if (t.h_g_km >= 40.0) out.sigma_bright_high_arcsec.push_back(sigma);
      }
    }
  }
  out.mean_normalised = sum_z / std::max(1, out.measured);
  out.rms_normalised = std::sqrt(sum_z2 / std::max(1, out.measured));
  return out;
}

}  // namespace starfix::sim
