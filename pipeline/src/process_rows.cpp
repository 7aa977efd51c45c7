#include "starfix/pipeline/process_rows.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "starfix/core/csv.hpp"
#include "starfix/core/units.hpp"

namespace starfix::pipeline {

ProcessRows process_rows(const std::string& name, const SequenceFrame& frame, int width_px) {
  ProcessRows out;
  std::ostringstream csv, stars, refr;
  if (!frame.error.empty()) {
    out.error = frame.error;
    // The 21 columns from mode to fov_x_sigma_deg empty, the reason in message.
    out.csv = name + ",error" + std::string(21, ',') + "," + csv_quoted(frame.error) + "\n";
    return out;
  }
  out.fallback_epoch = frame.fallback_epoch;
  out.note = frame.note;
  const pipeline::FrameResult& fr = frame.result;
  const starid::Solution& s = fr.solution;
  csv << name << "," << starid::to_string(s.status) << "," << s.mode << "," << fr.n_detected << "," << s.matches.size()
      << ",";
  if (s.status == starid::SolveStatus::kOk) {
    const Eigen::Matrix3d P = s.P / (kArcsec * kArcsec);
    csv << std::setprecision(12) << s.q_i_s.w() << "," << s.q_i_s.x() << "," << s.q_i_s.y() << "," << s.q_i_s.z() << ","
        << std::setprecision(5) << std::sqrt(0.5 * (P(0, 0) + P(1, 1))) << "," << std::sqrt(P(2, 2)) << "," << P(0, 0)
        << "," << P(0, 1) << "," << P(0, 2) << "," << P(1, 1) << "," << P(1, 2) << "," << P(2, 2) << ","
        << s.false_probability;
    out.solved = true;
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
  }
  csv << "," << s.candidates_tried << std::setprecision(4) << "," << fr.detect_ms << "," << fr.solve_ms << ",";
  if (s.status == starid::SolveStatus::kOk) {
    // The field of view the solution holds for (fitted with --fov-tolerance): fov = 2 atan(W / 2f).
    const double W = width_px, f = s.focal_px;
    csv << std::setprecision(9) << 2.0 * std::atan(0.5 * W / f) / kDeg << "," << std::setprecision(3)
        << s.focal_sigma_px * W / (f * f + 0.25 * W * W) / kDeg;
  } else {
    csv << ",";
  }
  csv << ",\n";  // message: empty for a frame that was read
  out.csv = csv.str();
  out.stars = stars.str();
  out.refraction = refr.str();
  return out;
}

}  // namespace starfix::pipeline
