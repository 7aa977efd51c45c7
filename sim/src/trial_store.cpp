#include "starfix/sim/trial_store.hpp"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "starfix/core/csv.hpp"
#include "starfix/core/text_file.hpp"

namespace starfix::sim {

namespace {
const char* kHeader = "# starfix e2e trial images v3";  // v3: attitude covariance as reported
}

std::string trial_run_key(const config::Scenario& sc, const std::string& catalog_path, const nav::Trajectory& truth,
                          std::uint64_t trial_seed) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a: a fingerprint, not a security hash
  auto add = [&h](const std::string& bytes) {
    for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xffu) * 1099511628211ull;  // separator, so concatenations differ
  };
  if (sc.sensor_file.empty()) throw std::invalid_argument("trial_run_key: the scenario names no sensor file");
  std::ifstream sensor(sc.sensor_file, std::ios::binary);
  if (!sensor) throw std::runtime_error(sc.sensor_file + ": cannot read the sensor file");
  std::ostringstream text;
  text << sensor.rdbuf();
  add(text.str());
  std::error_code ec;
  add(std::to_string(std::filesystem::file_size(catalog_path, ec)));
  // What the images depend on in the scenario: the true pose of every frame (trajectory, windows, pointing, rate),
  // the catalogue depth, the calibration frames, the centroider, the trial's seed and the noise draw. Filter settings
  // only re-run the filter.
  std::ostringstream q;
  q << std::setprecision(17) << trial_seed << ',' << sc.star_mag_limit << ',' << sc.calibration_darks << ','
    << sc.calibration_flats << ',' << sc.calibration_seed << ',' << sc.noise_seed << ',' << sc.centroid;
  if (sc.calibration_per_trial) q << ",calibration per trial";  // absent before the key: earlier runs' keys hold
  for (const auto& [k, w] : star_epochs(truth, sc.nav.star_rate_hz)) {
    const nav::TruthSample& s = truth.samples[k];
    q << ';' << k << ',' << w << ',' << s.r_i.x() << ',' << s.r_i.y() << ',' << s.r_i.z() << ',' << s.v_i.x() << ','
      << s.v_i.y() << ',' << s.v_i.z() << ',' << s.q_i_b.w() << ',' << s.q_i_b.x() << ',' << s.q_i_b.y() << ','
      << s.q_i_b.z();
  }
  add(q.str());
  std::ostringstream out;
  out << std::hex << std::setw(16) << std::setfill('0') << h;
  return out.str();
}

void save_trial_images(const std::string& path, const TrialImages& t, const std::string& run_key) {
  std::ostringstream os;
  os << kHeader << "\n# run " << run_key << "\n" << std::setprecision(17);
  for (const auto& f : t.frames)
    os << "F," << f.trial << ',' << f.window << ',' << f.t_s << ',' << f.status << ',' << f.mode << ',' << f.n_detected
       << ',' << f.n_matched << ',' << f.n_refraction << ',' << f.error_arcsec.x() << ',' << f.error_arcsec.y() << ','
       << f.error_arcsec.z() << ',' << f.sigma_arcsec.x() << ',' << f.sigma_arcsec.y() << ',' << f.sigma_arcsec.z()
       << ',' << f.render_ms << ',' << f.process_ms << '\n';
  for (const auto& [k, ep] : t.epochs) {
    os << "E," << k << ',' << (ep ? 1 : 0);
    if (ep) {
      const Quat& q = ep->q_i_s;
      os << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z();
      for (int i = 0; i < 3; ++i)
        for (int j = i; j < 3; ++j) os << ',' << ep->cov_s(i, j);
      os << ',' << ep->refraction.size();
      for (const auto& r : ep->refraction)
        os << ',' << r.u_star_i.x() << ',' << r.u_star_i.y() << ',' << r.u_star_i.z() << ',' << r.refraction_rad << ','
           << r.sigma_rad << ',' << (r.has_sensor_direction ? 1 : 0) << ',' << r.u_obs_s.x() << ',' << r.u_obs_s.y()
           << ',' << r.u_obs_s.z() << ',' << r.sigma_centroid_rad;
    }
    os << '\n';
  }
  os << "END\n";
  write_text_atomic(path, os.str());
}

std::optional<TrialImages> load_trial_images(const std::string& path, const std::string& run_key, bool* stale) {
  if (stale) *stale = false;
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::string line;
  if (!std::getline(in, line) || line != kHeader || !std::getline(in, line) || line != "# run " + run_key) {
    if (stale) *stale = true;
    return std::nullopt;
  }
  TrialImages t;
  bool complete = false;
  try {
    while (std::getline(in, line)) {
      if (line == "END") {
        complete = true;
        break;
      }
      if (line.empty()) continue;
      const std::vector<std::string> f = split_csv_line(line);
      if (f.empty()) continue;
      if (f[0] == "F" && f.size() == 17) {
        FrameRecord r;
        r.trial = std::stoi(f[1]);
        r.window = std::stoi(f[2]);
        r.t_s = std::stod(f[3]);
        r.status = f[4];
        r.mode = f[5];
        r.n_detected = std::stoi(f[6]);
        r.n_matched = std::stoi(f[7]);
        r.n_refraction = std::stoi(f[8]);
        r.error_arcsec = {std::stod(f[9]), std::stod(f[10]), std::stod(f[11])};
        r.sigma_arcsec = {std::stod(f[12]), std::stod(f[13]), std::stod(f[14])};
        r.render_ms = std::stod(f[15]);
        r.process_ms = std::stod(f[16]);
        t.frames.push_back(r);
      } else if (f[0] == "E" && f.size() >= 3) {
        const std::size_t k = std::stoul(f[1]);
        if (f[2] == "0") {
          t.epochs[k] = std::nullopt;
          continue;
        }
        nav::StarEpoch ep;
        ep.attitude_valid = true;
        ep.q_i_s = Quat(std::stod(f[3]), std::stod(f[4]), std::stod(f[5]), std::stod(f[6]));
        int c = 7;
        for (int i = 0; i < 3; ++i)
          for (int j = i; j < 3; ++j) ep.cov_s(i, j) = ep.cov_s(j, i) = std::stod(f[static_cast<std::size_t>(c++)]);
        const int n = std::stoi(f[static_cast<std::size_t>(c++)]);
        for (int i = 0; i < n; ++i) {
          nav::RefractionObservation r;
          r.u_star_i = {std::stod(f.at(static_cast<std::size_t>(c))), std::stod(f.at(static_cast<std::size_t>(c + 1))),
                        std::stod(f.at(static_cast<std::size_t>(c + 2)))};
          r.refraction_rad = std::stod(f.at(static_cast<std::size_t>(c + 3)));
          r.sigma_rad = std::stod(f.at(static_cast<std::size_t>(c + 4)));
          r.has_sensor_direction = f.at(static_cast<std::size_t>(c + 5)) == "1";
          r.u_obs_s = {std::stod(f.at(static_cast<std::size_t>(c + 6))),
                       std::stod(f.at(static_cast<std::size_t>(c + 7))),
                       std::stod(f.at(static_cast<std::size_t>(c + 8)))};
          r.sigma_centroid_rad = std::stod(f.at(static_cast<std::size_t>(c + 9)));
          c += 10;
          ep.refraction.push_back(r);
        }
        t.epochs[k] = ep;
      } else {
        return std::nullopt;
      }
    }
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (!complete) return std::nullopt;
  return t;
}

}  // namespace starfix::sim
